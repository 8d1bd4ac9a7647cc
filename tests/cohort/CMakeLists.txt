# Cohorts (Snakemake, Slurm) and the PACS loop (Orthanc plugin): shell tests that
# drive the real engines (owner: cohort).  Release builds only: they run the
# tubetree program and start services, which a sanitizer build would only slow.
if(TT_MESHER_ONLY OR TT_SANITIZE OR TT_FUZZ)
  return()
endif()
set(dir ${CMAKE_CURRENT_SOURCE_DIR})
set(work ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME cohort_snakemake_three_studies
         COMMAND bash ${dir}/cohort_test.sh $<TARGET_FILE:tubetree> ${work}/cohort)
set_tests_properties(cohort_snakemake_three_studies PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
add_test(NAME cohort_slurm_single_node
         COMMAND bash ${dir}/slurm_test.sh $<TARGET_FILE:tubetree> ${work}/slurm)
set_tests_properties(cohort_slurm_single_node PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)
if(TARGET tubetree_orthanc)
  add_test(NAME orthanc_plugin_surface_segmentation
           COMMAND bash ${dir}/orthanc_test.sh $<TARGET_FILE:tubetree>
                   $<TARGET_FILE:tubetree_orthanc> ${work}/orthanc)
  set_tests_properties(orthanc_plugin_surface_segmentation PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
