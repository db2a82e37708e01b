#include "ironbag/eval/split.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"

namespace ironbag::eval {
namespace {

/// Fisher-Yates with a fixed generator, so a split never depends on the standard library's
/// shuffle algorithm. The modulo bias of a 64-bit draw over data-set sized ranges is < 1e-12.
template <typename T>
void shuffle(std::vector<T>& items, std::mt19937_64& rng) {
  for (std::size_t i = items.size(); i > 1; --i) std::swap(items[i - 1], items[rng() % i]);
}

/// round(fraction * n), kept in [1, n - 1] so both sides are non-empty (n >= 2).
std::size_t training_count(std::size_t n, double fraction) {
  const auto wanted = static_cast<std::size_t>(std::llround(fraction * static_cast<double>(n)));
  return std::clamp<std::size_t>(wanted, 1, n - 1);
}

std::mt19937_64 round_rng(std::uint64_t seed, int round, int class_index) {
  return std::mt19937_64(mix64(mix64(seed) ^ mix64(static_cast<std::uint64_t>(round) << 20 ^
                                                   static_cast<std::uint64_t>(class_index))));
}

std::vector<std::vector<std::size_t>> scans_by_class(const io::Dataset& dataset) {
  std::vector<std::vector<std::size_t>> by_class(dataset.classes.size());
  for (std::size_t i = 0; i < dataset.scans.size(); ++i) {
    const int c = dataset.scans[i].class_index;
    if (c < 0 || static_cast<std::size_t>(c) >= by_class.size())
      throw InputError(dataset.scans[i].path + ": class index out of range");
    by_class[static_cast<std::size_t>(c)].push_back(i);
  }
  return by_class;
}

void split_random_class(const std::vector<std::size_t>& scans, double fraction, std::mt19937_64& rng, Split& out) {
  std::vector<std::size_t> order = scans;
  shuffle(order, rng);
  const std::size_t n_train = training_count(order.size(), fraction);
  out.train.insert(out.train.end(), order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n_train));
  out.test.insert(out.test.end(), order.begin() + static_cast<std::ptrdiff_t>(n_train), order.end());
}

void split_object_class(const io::Dataset& dataset, const std::vector<std::size_t>& scans, double fraction,
                        std::mt19937_64& rng, Split& out, const std::string& class_name) {
  std::map<std::string, std::vector<std::size_t>> by_object;  // sorted: order independent of listing
  for (std::size_t i : scans) by_object[dataset.scans[i].object].push_back(i);
  if (by_object.size() < 2)
    throw InputError("class '" + class_name + "' has " + std::to_string(by_object.size()) +
                     " object(s); the object protocol needs at least two per class");
  std::vector<const std::vector<std::size_t>*> objects;
  for (const auto& [name, list] : by_object) objects.push_back(&list);
  shuffle(objects, rng);
  const std::size_t n_train = training_count(objects.size(), fraction);
  for (std::size_t o = 0; o < objects.size(); ++o) {
    auto& side = o < n_train ? out.train : out.test;
    side.insert(side.end(), objects[o]->begin(), objects[o]->end());
  }
}

}  // namespace

const char* to_string(Protocol protocol) { return protocol == Protocol::Random ? "random" : "object"; }

Protocol protocol_from_string(const std::string& name) {
  if (name == "random") return Protocol::Random;
  if (name == "object") return Protocol::Object;
  throw InputError("unknown protocol '" + name + "' (random or object)");
}

Split make_split(const io::Dataset& dataset, Protocol protocol, double train_fraction, std::uint64_t seed,
                 int round) {
  if (!(train_fraction > 0.0 && train_fraction < 1.0))
    throw InputError("train fraction " + std::to_string(train_fraction) + " is not in (0, 1)");
  const auto by_class = scans_by_class(dataset);
  Split out;
  for (std::size_t c = 0; c < by_class.size(); ++c) {
    if (by_class[c].size() < 2)
      throw InputError("class '" + dataset.classes[c] + "' has " + std::to_string(by_class[c].size()) +
                       " scan(s); a split needs at least two");
    auto rng = round_rng(seed, round, static_cast<int>(c));
    if (protocol == Protocol::Random)
      split_random_class(by_class[c], train_fraction, rng, out);
    else
      split_object_class(dataset, by_class[c], train_fraction, rng, out, dataset.classes[c]);
  }
  std::sort(out.train.begin(), out.train.end());
  std::sort(out.test.begin(), out.test.end());
  return out;
}

}  // namespace ironbag::eval
