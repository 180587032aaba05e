#pragma once
// What a ground command prints and exits with when the vehicle refuses a package or does not answer.

#include <iostream>
#include <string>

#include "ama/station/station.hpp"

namespace ama {

/// For an upload that was not accepted: prints "rejected by VEHICLE: reason" (exit 3) or
/// "timeout: reason" (exit 4) on `report` (default standard output) and returns the exit status.
inline int refused_exit(const station::UploadOutcome& out, const std::string& vehicle,
                        std::ostream& report = std::cout) {
  if (out.result == station::UploadResult::rejected) {
    report << "rejected by " << vehicle << ": " << out.reason << "\n";
    return 3;
  }
  report << "timeout: " << out.reason << "\n";
  return 4;
}

}  // namespace ama
