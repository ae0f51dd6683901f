# A study as a Slurm job array on a real single-node cluster started for the test from Debian's
# slurm-wlm and munge (label slurm; in the default run, so CI runs it). It needs root (slurmd runs jobs
# as their users) and fails, with the daemons' own log lines, if the cluster does not come up.
add_test(NAME slurm/a-study-as-a-job-array-with-a-requeued-and-a-cancelled-task-merges-to-the-local-study
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:aplnav> ${PROJECT_SOURCE_DIR})
# RUN_SERIAL: the cluster's tasks want the machine's cores, and timing-free but bounded waits should not
# compete with other tests
set_tests_properties(slurm/a-study-as-a-job-array-with-a-requeued-and-a-cancelled-task-merges-to-the-local-study
  PROPERTIES LABELS slurm TIMEOUT 600 RUN_SERIAL TRUE)
