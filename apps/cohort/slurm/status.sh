#!/usr/bin/env bash
# Snakemake --cluster-status for Slurm: the job id sbatch --parsable printed
# ("ID" or "ID;CLUSTER") -> running | success | failed, from scontrol (the
# controller remembers a finished job for MinJobAge, 300 s by default), else
# from sacct when accounting is there.  A job neither knows is taken as done:
# Snakemake then checks its output (a study without status.json fails).
id=${1%%;*}
state=$(scontrol show job "$id" -o 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
if [ -z "$state" ] && command -v sacct >/dev/null; then
  state=$(sacct -j "$id" -X -n -P -o State 2>/dev/null | head -1 | awk '{print $1}')
fi
case "$state" in
  PENDING|CONFIGURING|RUNNING|COMPLETING|SUSPENDED|REQUEUED|REQUEUE_HOLD|REQUEUE_FED|RESIZING|SIGNALING|STAGE_OUT|STOPPED|RESV_DEL_HOLD)
    echo running ;;
  COMPLETED|"") echo success ;;
  *) echo failed ;;
esac
