# The job driver: the only module that runs things in parallel (TBB).
tnm_module(pipeline
  SOURCES run_job.cpp job_plan.cpp tiled_job.cpp input_hash.cpp input_report.cpp resume.cpp feature_checks.cpp
  PUBLIC_DEPS tnm_config tnm_io tnm_geo tnm_construct tnm_decimate tnm_store tnm_export tnm_partition
  PRIVATE_DEPS TBB::tbb)
