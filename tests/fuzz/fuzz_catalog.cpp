// Fuzz target: the simulator's model catalog TSV (sim::parse_catalog on a stream in memory).
// Invariants: every entry has an archive and a model, a class and an instance fit as folder
// names, distinct instances, sizes finite and > 0, a finite rotation when there is one, and lines
// in increasing order after the header.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <set>
#include <sstream>

#include "fuzz_check.hpp"
#include "ironbag/sim/catalog.hpp"

namespace {
bool is_slug(const std::string& s) {
  if (s.empty() || s == "." || s == "..") return false;
  for (const char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.'))
      return false;
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ironbag;
  std::istringstream in{std::string(fuzz::as_text(data, size))};
  std::vector<sim::CatalogEntry> entries;
  try {
    entries = sim::parse_catalog(in, fuzz::kName);
  } catch (const Error& e) {
    fuzz::check_reader_error(e);
    return 0;
  }
  std::set<std::string> instances;
  int line = 1;
  for (const sim::CatalogEntry& e : entries) {
    IRONBAG_FUZZ_CHECK(!e.archive.empty() && !e.model.empty(), "empty archive or model");
    IRONBAG_FUZZ_CHECK(is_slug(e.class_name) && is_slug(e.instance), e.class_name + " / " + e.instance);
    IRONBAG_FUZZ_CHECK(instances.insert(e.instance).second, "duplicate instance " + e.instance);
    IRONBAG_FUZZ_CHECK(e.size_cm.allFinite() && (e.size_cm.array() > 0.0).all(), "size not finite and > 0");
    IRONBAG_FUZZ_CHECK(!e.rotation || e.rotation->allFinite(), "non-finite rotation");
    IRONBAG_FUZZ_CHECK(e.line > line, "lines out of order");
    line = e.line;
  }
  return 0;
}
