// Models under faults (docs/model-format.md "How the writer writes", docs/reliability.md): a
// writer killed with SIGKILL in the middle of writing a model, whether a child process saving a
// large model or the `ironbag train` command, leaves the previous model in place and loadable,
// and whatever temporary file it leaves is neither the model nor taken for one.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include "ironbag/classify/model_file.hpp"
#include "ironbag/classify/outlier.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "support/paths.hpp"

namespace {

namespace fs = std::filesystem;
using namespace ironbag;
using test::TempDir;

/// A consistent model with `signatures` training signatures of `words` words (IRON descriptor of
/// 2*1*2 = 4 values, 3 whitened dimensions, 2 classes): about 4 * signatures * words bytes.
Model model_of(int signatures, int words, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const auto random = [&](Eigen::Index rows, Eigen::Index cols) {
    RowMatrixf m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = unit(rng);
    return m;
  };
  Model m;
  m.config = preset_config("paper");  // the paper's sections only (docs/model-format.md)
  m.config.iron.distance_bins = 1;
  m.config.iron.angle_bins = 2;
  m.config.codebook.words = words;
  m.class_names = {"one", "two"};
  m.whitening.mean = random(4, 1).col(0);
  m.whitening.transform = random(4, 3);
  m.codebook = random(words, 3);
  m.signatures = random(signatures, words);
  for (int i = 0; i < signatures; ++i) m.labels.push_back(i % 2);
  for (int c = 0; c < 2; ++c) m.gaussians.push_back({random(words, 1).col(0), random(words, words)});
  m.threshold = rejection_threshold(words, m.config.outlier.p);
  return m;
}

// Eigen's == asserts equal sizes (a build with assertions aborts): compare the sizes first.
template <class M>
bool same_matrix(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && a == b;
}

bool same(const Model& a, const Model& b) {
  return a.class_names == b.class_names && same_matrix(a.signatures, b.signatures) && a.labels == b.labels &&
         same_matrix(a.codebook, b.codebook) && same_matrix(a.whitening.transform, b.whitening.transform) &&
         a.threshold == b.threshold;
}

/// The temporary files of `target` (`<target>.tmp-<pid>-<n>`, docs/model-format.md) in its folder.
std::vector<fs::path> temporaries(const fs::path& target) {
  std::vector<fs::path> found;
  const std::string prefix = target.filename().string() + ".tmp-";
  for (const auto& entry : fs::directory_iterator(target.parent_path()))
    if (entry.path().filename().string().rfind(prefix, 0) == 0) found.push_back(entry.path());
  return found;
}

/// A temporary file is not taken for a model: its name does not end in the model's extension,
/// no reader takes it for a cloud, and a partial one does not load.
void expect_not_a_model(const fs::path& temp, std::uintmax_t complete_size) {
  EXPECT_NE(temp.extension(), ".ibm") << temp;
  EXPECT_FALSE(io::is_cloud_file(temp.string())) << temp;
  if (fs::file_size(temp) < complete_size) {
    EXPECT_THROW(load_model(temp.string()), ModelFileError) << temp;
  }
}

TEST(ModelFaults, WriterKilledMidWriteLeavesThePreviousModel) {
  TempDir dir;
  const fs::path target = dir / "model.ibm";
  const Model previous = model_of(50, 8, 1);
  save_model(previous, target.string());
  // 48 MB of signatures: writing them takes long enough to be caught in the middle.
  const Model large = model_of(300000, 40, 2);
  const std::uintmax_t large_size = save_model_to_memory(large).size();
  int killed_mid_write = 0, attempts = 0;
  for (; attempts < 10 && killed_mid_write < 2; ++attempts) {
    for (const fs::path& temp : temporaries(target)) fs::remove(temp);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      try {
        save_model(large, target.string());
      } catch (...) {
        _exit(1);
      }
      _exit(0);
    }
    // Kill it as soon as its temporary file holds some of the model but not all of it.
    bool mid_write = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!mid_write && std::chrono::steady_clock::now() < deadline && waitpid(child, nullptr, WNOHANG) == 0) {
      for (const fs::path& temp : temporaries(target)) {
        std::error_code ec;
        const std::uintmax_t size = fs::file_size(temp, ec);
        if (!ec && size > 0 && size < large_size) {
          kill(child, SIGKILL);
          mid_write = true;
          break;
        }
      }
      if (!mid_write) std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    if (!mid_write) kill(child, SIGKILL);  // missed the moment (or done): clean up, try again
    int status = 0;
    waitpid(child, &status, 0);
    const Model now = load_model(target.string());  // never a half-written model
    if (mid_write) {
      ++killed_mid_write;
      EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
      EXPECT_TRUE(same(now, previous)) << "the model changed although its writer died before the rename";
      const std::vector<fs::path> left = temporaries(target);
      EXPECT_EQ(left.size(), 1u);
      for (const fs::path& temp : left) expect_not_a_model(temp, large_size);
    } else {
      EXPECT_TRUE(same(now, previous) || same(now, large));
    }
    save_model(previous, target.string());  // the next attempt starts from the previous model again
  }
  EXPECT_GE(killed_mid_write, 1) << "no writer was caught in the middle of writing in " << attempts << " attempts";
}

TEST(ModelFaults, TrainerKilledWhileWritingLeavesThePreviousModel) {
  TempDir dir;
  const fs::path data = dir / "shapes", target = dir / "model.ibm", config = dir / "config.json";
  const std::string cli = test::cli_path().string();
  const auto made = test::run_command(cli + " dataset shapes --quiet --out " + data.string() +
                                      " --shapes box,sphere,cylinder --scans-per-class 12 --seed 5");
  ASSERT_EQ(made.status, 0) << made.err;
  const std::string train = cli + " train --quiet --threads 1 --data " + data.string() + " --out " + target.string();
  test::write_file(config, "{\"codebook\": {\"words\": 6, \"seed_factor\": 4}}\n");
  const auto first = test::run_command(train + " --config " + config.string());
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string previous = test::read_file(target);
  // Train again (other words: another model) and kill the trainer the moment its temporary file
  // appears; if that moment is missed, at a time that grows from attempt to attempt.
  test::write_file(config, "{\"codebook\": {\"words\": 7, \"seed_factor\": 4}}\n");
  int caught = 0;
  for (int attempt = 0; attempt < 6 && caught == 0; ++attempt) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      const std::string command = train + " --config " + config.string() + " >/dev/null 2>&1";
      execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    const auto start = std::chrono::steady_clock::now();
    const auto give_up = start + std::chrono::milliseconds(200 * (attempt + 1));
    bool killed = false;
    while (!killed && waitpid(child, nullptr, WNOHANG) == 0) {
      if (!temporaries(target).empty() || std::chrono::steady_clock::now() > give_up) {
        kill(child, SIGKILL);
        killed = true;
        caught += temporaries(target).empty() ? 0 : 1;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    int status = 0;
    waitpid(child, &status, 0);
    const Model now = load_model(target.string());  // loads: the old model or, if renamed in time, the new one
    const std::string bytes = test::read_file(target);
    if (killed) {
      EXPECT_TRUE(bytes == previous || now.config.codebook.words == 7);
      for (const fs::path& temp : temporaries(target)) {
        expect_not_a_model(temp, fs::file_size(target));
        fs::remove(temp);
      }
    }
    if (bytes != previous) test::write_file(target, previous);
  }
  if (caught == 0) GTEST_SKIP() << "the trainer was never caught with its temporary file open (timing)";
}

}  // namespace
