#pragma once
// The bodies of the station commands an operator also runs from the live view (`ama-ground
// serve`): the same code for the command line and the page. Each takes the command's arguments
// (as after `ama-ground NAME`), writes what the command prints on standard output to `report` and
// its progress and diagnostics to `notes`, and returns the command's exit status (see its help in
// station_commands.cpp: 0 done, 1 model / synthesis / file error, 3 rejected by the vehicle, 4 no
// answer). Usage errors throw cli::UsageError, a missing signing key SigningKeyError.

#include <ostream>
#include <string>
#include <vector>

namespace ama::cli {

int deploy(const std::vector<std::string>& argv, std::ostream& report, std::ostream& notes);
int update(const std::vector<std::string>& argv, std::ostream& report, std::ostream& notes);
int command(const std::vector<std::string>& argv, std::ostream& report, std::ostream& notes);

}  // namespace ama::cli
