# The store: tile files (format in README.md), manifest.json, atomic writes.
# Plain POSIX I/O; nlohmann-json only for the manifest. Checkpoint files hold the
# decimator's state (LevelCheckpoint), hence the dependency on tnm_decimate.
tnm_module(store
  SOURCES byte_codec.cpp framed_file.cpp tile_file.cpp border_file.cpp checkpoint_file.cpp atomic_file.cpp manifest.cpp
          background_sync.cpp
  PUBLIC_DEPS tnm_model tnm_decimate nlohmann_json::nlohmann_json)
