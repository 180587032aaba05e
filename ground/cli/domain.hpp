#pragma once
// The DDS domain of a ground command: --domain N, else $AMA_DDS_DOMAIN, else 0.

#include <cstdint>

#include "ama/common/cli.hpp"

namespace ama {

inline std::uint32_t cli_domain(const cli::Args& args) { return cli::dds_domain(args); }

}  // namespace ama
