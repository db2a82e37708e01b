#pragma once
// Train/test splits of a data set for evaluation rounds (paper VI-D).
//   random: the paper's protocol: a fraction of the scans of every class, drawn at random,
//           trains; the rest tests. (Drawn per class, so every class keeps the fraction.)
//   object: whole objects are held out: a fraction of the objects of every class trains, the
//           scans of the other objects test; every class keeps >= 1 object on each side.
#include <cstdint>
#include <string>
#include <vector>

#include "ironbag/io/dataset.hpp"

namespace ironbag::eval {

enum class Protocol { Random, Object };
const char* to_string(Protocol protocol);
/// "random" or "object"; throws InputError otherwise.
Protocol protocol_from_string(const std::string& name);

struct Split {
  std::vector<std::size_t> train;  ///< indices into Dataset::scans, ascending
  std::vector<std::size_t> test;   ///< indices into Dataset::scans, ascending
};

/// Split of round `round` (0-based): deterministic in (seed, round), different across rounds.
/// Per class, the training side gets round(fraction * n) scans (random) or objects (object),
/// clamped so both sides keep at least one. Throws InputError when `train_fraction` is not in
/// (0, 1) or a class has fewer than two scans (random) or two objects (object).
Split make_split(const io::Dataset& dataset, Protocol protocol, double train_fraction, std::uint64_t seed,
                 int round);

}  // namespace ironbag::eval
