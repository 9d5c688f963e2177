tnm_module(core
  SOURCES log.cpp timer.cpp checksum.cpp huge_pages.cpp
  PUBLIC_DEPS spdlog::spdlog fmt::fmt
  PRIVATE_DEPS ZLIB::ZLIB)
