# Config: JobConfig, its YAML loader/validator (schema: configs/README.md) and the
# effective-config writer. yaml-cpp stays private to this module.
tnm_module(config
  SOURCES load_config.cpp config_to_yaml.cpp
  PUBLIC_DEPS tnm_model
  PRIVATE_DEPS yaml-cpp)
