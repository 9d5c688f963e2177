#pragma once
// The effective config of a job as YAML: every field, defaults included, paths absolute.
// Written beside the output (STYLE habit 8) it documents exactly what ran; the text is a
// pure function of the JobConfig (JobConfig::file is not in it), so it can be hashed as
// the job's configuration fingerprint.
#include <string>

#include "config/job_config.hpp"

namespace tnm {

// YAML text that load_config reads back to an equal JobConfig (except JobConfig::file,
// which is the file it is loaded from). Numbers are written in shortest round-trip form.
std::string config_to_yaml(const JobConfig& cfg);

}  // namespace tnm
