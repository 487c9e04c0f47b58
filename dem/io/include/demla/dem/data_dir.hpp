#pragma once
// Where the project's data (scenes/, gates/, calibration/) is found.
#include <filesystem>
#include <vector>

namespace demla::dem {

// The project's data folder: $DEMLA_DATA_DIR when set (then only it); else <program
// folder>/../share/demla (an installed demla); else this build's source data/; else the install
// prefix's share/demla. The first that holds calibration/demla.txt; empty when none does. The
// candidates, in that order, for messages.
std::filesystem::path project_data_dir();
std::vector<std::filesystem::path> project_data_dir_candidates();
// The project's calibration, <project_data_dir()>/calibration/demla.txt ("auto" in a cliff file
// and `demla tension`); empty when no data folder is found.
std::filesystem::path project_calibration_file();

}  // namespace demla::dem
