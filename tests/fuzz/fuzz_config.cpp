// Fuzz target: the --config JSON (config_from_json).
// Invariants: a config that parses validates, and config_to_json writes it so that it parses back
// to the same text (every field the same bits).
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"
#include "ironbag/core/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ironbag;
  const std::string text(fuzz::as_text(data, size));
  Config config;
  try {
    config = config_from_json(text, fuzz::kName);
  } catch (const ConfigError& e) {
    IRONBAG_FUZZ_CHECK(std::string_view(e.what()).starts_with(fuzz::kName + ": "), e.what());
    return 0;
  }
  try {
    config.validate();
    const std::string json = config_to_json(config);
    const Config again = config_from_json(json, "round trip");
    IRONBAG_FUZZ_CHECK(config_to_json(again) == json, "config_to_json does not round-trip");
  } catch (const Error& e) {
    fuzz::invariant_failed("a parsed config validates and round-trips", __FILE__, __LINE__, e.what());
  }
  return 0;
}
