#pragma once
/// The controller and update file formats (JSON; docs/controller-format.md).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "ama/common/controller.hpp"
#include "ama/common/result.hpp"

namespace ama {

inline constexpr int kControllerFileVersion = 1;

/// Serialises a controller as a JSON document (one line per transition).
[[nodiscard]] std::string controller_to_json(const Controller& c);
/// Parses and validates a controller document: well-formed, known version, every index in
/// range, and the stated hash equal to the content's hash.
[[nodiscard]] Result<Controller> controller_from_json(std::string_view text);

[[nodiscard]] std::string update_to_json(const ControllerUpdate& u);
/// Parses and validates an update document (as controller_from_json, plus the state map's range).
[[nodiscard]] Result<ControllerUpdate> update_from_json(std::string_view text);

/// Reads a whole file; fails with the OS reason.
/// The largest input file read_file reads (models, missions, controllers, records): 1 GiB.
inline constexpr std::uint64_t kMaxInputFileBytes = std::uint64_t{1} << 30;
/// The whole content of a regular file; a directory, FIFO, device or socket is refused at once (a
/// FIFO is never waited on), and so is a file larger than kMaxInputFileBytes.
[[nodiscard]] Result<std::string> read_file(const std::filesystem::path& path);
/// Writes `content` to `path` atomically: a temporary file in the same folder, fsync, rename,
/// fsync of the folder. Readers see either the old or the new file, never a partial one.
[[nodiscard]] Result<bool> write_file_atomic(const std::filesystem::path& path, std::string_view content);

}  // namespace ama
