#pragma once
// The fuzz targets (docs/building.md, "Fuzzing"). Each takes any bytes and must neither crash, nor
// hang, nor break an invariant (a broken invariant aborts). libFuzzer drives them in the `fuzz`
// preset (fuzz_main.cpp); fuzz_replay_test replays the kept inputs through the same functions.
#include <cstddef>
#include <cstdint>

namespace ama::fuzz {

using Target = int (*)(const std::uint8_t* data, std::size_t size);

int fsp(const std::uint8_t* data, std::size_t size);              ///< parse + compile a model text
int mission(const std::uint8_t* data, std::size_t size);          ///< mission file reader
int modules(const std::uint8_t* data, std::size_t size);          ///< modules file reader
int world(const std::uint8_t* data, std::size_t size);            ///< simulator world file reader
int controller_file(const std::uint8_t* data, std::size_t size);  ///< controller / update file readers (both forms)
int wire_controller(const std::uint8_t* data, std::size_t size);  ///< ControllerPackage decoder
int wire_update(const std::uint8_t* data, std::size_t size);      ///< UpdatePackage decoder
int wire_module(const std::uint8_t* data, std::size_t size);      ///< ModulePackage decoder
int wire_command(const std::uint8_t* data, std::size_t size);     ///< Command checks

/// Aborts when `ok` is false: an invariant the target checks.
void require(bool ok, const char* what);

}  // namespace ama::fuzz
