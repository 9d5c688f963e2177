# Config: JobConfig and its YAML loader/validator (schema: configs/README.md).
# yaml-cpp stays private to this module; everyone else sees only JobConfig.
tnm_module(config
  SOURCES load_config.cpp
  PUBLIC_DEPS tnm_model
  PRIVATE_DEPS yaml-cpp)
