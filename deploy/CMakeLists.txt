# The cluster engines of a sharded build (deploy/README.md): the Slurm
# submit script and the Kubernetes manifests, tested here.
#  - slurm_script_dry_run: robohop-slurm.sh's sbatch scripts and refusals,
#    no cluster needed.
#  - slurm_sharded_map: a real single-node Slurm that the test starts and
#    stops (root, Debian's slurmctld slurmd munge slurm-client; skipped,
#    exit 77, without them): a 4-task array + afterok merge of Gardens
#    Point day_left (a simulator teach run when the data is absent) equals
#    one `robohop map` run; a failed task cancels the merge; resubmitted
#    after the repair, the finished shards are kept.
#  - kubernetes_manifests: the manifests parse (PyYAML) and agree (Indexed,
#    completions == --shard auto/N, the shared claim); skipped without PyYAML.
add_test(NAME slurm_script_dry_run
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm_script.sh $<TARGET_FILE:robohop>)
add_test(NAME slurm_sharded_map
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm.sh $<TARGET_FILE:robohop>
                 ${PROJECT_SOURCE_DIR}/../shared/data/gardens_point/day_left)
set_tests_properties(slurm_sharded_map PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
if(EXISTS /usr/bin/python3)
  add_test(NAME kubernetes_manifests
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/kubernetes/check_manifests.py)
  set_tests_properties(kubernetes_manifests PROPERTIES SKIP_RETURN_CODE 77)
endif()
