// Fuzz target: the model file (load_model_from_memory, docs/model-format.md).
// Each input is loaded twice: as it is (mutations mostly break the CRC-32, which must be refused),
// and with its last four bytes replaced by the right CRC-32, so that the fuzzer reaches the header
// and the sections behind the checksum. Invariants for a model that loads: find_inconsistency
// finds nothing; save_model_to_memory writes it and loading that gives the same model; and a
// Classifier over it classifies a small fixed cloud or refuses it with an ironbag::Error.
#include <boost/crc.hpp>
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"
#include "ironbag/classify/classifier.hpp"
#include "ironbag/classify/model_file.hpp"
#include "ironbag/core/config.hpp"

namespace {

using namespace ironbag;

bool same(const Model& a, const Model& b) {
  if (config_to_json(a.config) != config_to_json(b.config) || a.class_names != b.class_names ||
      a.threshold != b.threshold || a.labels != b.labels || a.gaussians.size() != b.gaussians.size())
    return false;
  if (a.whitening.mean != b.whitening.mean || a.whitening.transform != b.whitening.transform ||
      a.codebook != b.codebook || a.signatures != b.signatures)
    return false;
  for (std::size_t c = 0; c < a.gaussians.size(); ++c)
    if (a.gaussians[c].mean != b.gaussians[c].mean || a.gaussians[c].inverse_cov != b.gaussians[c].inverse_cov)
      return false;
  return true;
}

/// Two walls meeting at a corner, 1 cm apart: enough points for a few NDT cells and descriptors.
const Cloud& corner_cloud() {
  static const Cloud cloud = [] {
    Cloud c;
    for (int i = 0; i < 40; ++i)
      for (int j = 0; j < 40; ++j) {
        c.emplace_back(0.01f * static_cast<float>(i), 0.01f * static_cast<float>(j), 1.0f);
        c.emplace_back(0.0f, 0.01f * static_cast<float>(j), 1.0f + 0.01f * static_cast<float>(i));
      }
    return c;
  }();
  return cloud;
}

void check_loaded(const Model& model) {
  IRONBAG_FUZZ_CHECK(find_inconsistency(model).empty(), find_inconsistency(model));
  std::string saved;
  try {
    saved = save_model_to_memory(model);
  } catch (const Error& e) {
    fuzz::invariant_failed("a loaded model saves", __FILE__, __LINE__, e.what());
  }
  Model again;
  try {
    again = load_model_from_memory(saved, "resaved");
  } catch (const Error& e) {
    fuzz::invariant_failed("a resaved model loads", __FILE__, __LINE__, e.what());
  }
  IRONBAG_FUZZ_CHECK(same(model, again), "save and load do not round-trip");
  try {
    Classifier classifier(model);
    const Classification c = classifier.classify(corner_cloud());
    IRONBAG_FUZZ_CHECK(c.label >= -1 && c.label < static_cast<int>(model.class_names.size()), "label out of range");
    IRONBAG_FUZZ_CHECK(c.weights.size() == model.class_names.size(), "one weight per class");
  } catch (const InputError&) {  // the model's config gives this cloud no descriptor
  } catch (const ConfigError&) {  // (cannot happen: a loaded config validates)
    fuzz::invariant_failed("a loaded model's config is usable", __FILE__, __LINE__, "ConfigError");
  }
}

void load(std::string_view bytes) {
  Model model;
  try {
    model = load_model_from_memory(bytes, fuzz::kName);
  } catch (const ModelFileError& e) {
    IRONBAG_FUZZ_CHECK(e.path() == fuzz::kName && std::string_view(e.what()).starts_with(fuzz::kName + ": "), e.what());
    return;
  }
  check_loaded(model);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = fuzz::as_text(data, size);
  load(bytes);
  if (size < 4) return 0;
  std::string fixed(bytes);
  boost::crc_32_type crc;
  crc.process_bytes(fixed.data(), fixed.size() - 4);
  const std::uint32_t value = crc.checksum();
  for (int k = 0; k < 4; ++k) fixed[fixed.size() - 4 + static_cast<std::size_t>(k)] = static_cast<char>((value >> (8 * k)) & 0xff);
  if (fixed != bytes) load(fixed);
  return 0;
}
