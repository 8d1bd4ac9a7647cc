# Snakemake profile: the cohort workflow on Slurm, one batch job per study
# (generic cluster mode: any Slurm, no accounting database needed).
#   snakemake -s apps/cohort/Snakefile --profile apps/cohort/slurm --config studies=... out=...
# Cores and memory per study come from the Snakefile (threads, mem_mb: 1-2 cores, memory
# from the input's size, doubled on the retry after a failed job).  Add site options
# (--partition, --account, --time, --qos) to "cluster" in a copy of this folder.
cluster: "sbatch --parsable --job-name=tubetree-{rule}-{wildcards.id} --nodes=1 --ntasks=1 --cpus-per-task={threads} --mem={resources.mem_mb}M --output={log}.slurm"
cluster-status: "status.sh"
cluster-cancel: "scancel"
jobs: 200
keep-going: true
restart-times: 1
rerun-incomplete: true
latency-wait: 60
max-jobs-per-second: 10
max-status-checks-per-second: 5
