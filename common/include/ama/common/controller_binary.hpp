#pragma once
/// The compact binary form of controllers and updates (docs/controller-format.md, "Binary form"):
/// the canonical CSR arrays the controller hash covers, a label table, the bindings as indices and,
/// for an update, its header and state map; versioned, sized, and closed by a SHA-256 of every
/// byte before it. Read with a bounds check before every allocation: a truncated or corrupted file
/// is refused with the reason, never used. The vehicle keeps its controllers in this form; JSON
/// stays the form people read and write. The loaders below accept both, told apart by content.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "ama/common/controller.hpp"
#include "ama/common/result.hpp"

namespace ama {

inline constexpr std::uint32_t kBinaryFormatVersion = 1;
/// The first 8 bytes of a binary controller and of a binary update.
inline constexpr std::string_view kBinaryControllerMagic{"AMA-CTL\x1a", 8};
inline constexpr std::string_view kBinaryUpdateMagic{"AMA-UPD\x1a", 8};

[[nodiscard]] std::string controller_to_binary(const Controller& c);
[[nodiscard]] std::string update_to_binary(const ControllerUpdate& u);
/// Reads a binary controller: magic, version, sizes within the limits and within the bytes
/// present, every index in range, rows canonical, the closing digest and the stated hash equal
/// to the content's hash.
[[nodiscard]] Result<Controller> controller_from_binary(std::string_view bytes);
/// Reads a binary update (as controller_from_binary, plus the state map's range).
[[nodiscard]] Result<ControllerUpdate> update_from_binary(std::string_view bytes);

/// Whether `bytes` starts as a binary document (either magic), i.e. is not JSON.
[[nodiscard]] bool is_binary_document(std::string_view bytes);

/// A controller document in either form, detected by content.
[[nodiscard]] Result<Controller> controller_from_document(std::string_view bytes);
/// An update document in either form, detected by content.
[[nodiscard]] Result<ControllerUpdate> update_from_document(std::string_view bytes);

/// Loads a controller file in either form. A binary file is read in place, section by section
/// into the controller's arrays (no copy of the whole file is held); a JSON file is read whole.
[[nodiscard]] Result<Controller> load_controller_file(const std::filesystem::path& path);
/// Loads an update file in either form (as load_controller_file).
[[nodiscard]] Result<ControllerUpdate> load_update_file(const std::filesystem::path& path);

/// Writes the binary form of `c` / `u` to `path` atomically (write_file_atomic).
[[nodiscard]] Result<bool> write_controller_binary(const std::filesystem::path& path, const Controller& c);
[[nodiscard]] Result<bool> write_update_binary(const std::filesystem::path& path, const ControllerUpdate& u);

}  // namespace ama
