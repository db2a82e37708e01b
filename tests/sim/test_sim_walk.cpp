// Walk capture (scanner.hpp walk_view, docs/sim.md "Capture modes"): the frames of one continuous
// recording around the object at the sensor's frame rate, as the paper recorded (section III).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <tbb/parallel_for.h>

#include <nlohmann/json.hpp>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/catalog_dataset.hpp"
#include "ironbag/sim/depth_sensor_rng.hpp"
#include "ironbag/sim/scanner_folder.hpp"
#include "sim_meshes.hpp"
#include "support/paths.hpp"

namespace ironbag::sim {
namespace {
namespace fs = std::filesystem;

constexpr std::uint64_t kSeed = 7;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// A person-sized box standing on the floor (footprint 0.5 x 0.5 m, 1.7 m tall).
Box person_box() { return {{-0.25, -0.25, 0.0}, {0.25, 0.25, 1.7}}; }

ViewConfig walk_config() {
  ViewConfig c;
  c.capture = Capture::Walk;
  return c;
}

std::vector<View> record(const Box& box, const ViewConfig& c, std::uint64_t seed, int frames) {
  std::vector<View> views;
  for (int i = 0; i < frames; ++i) views.push_back(walk_view(box, c, CameraIntrinsics::vga(), seed, i));
  return views;
}

double horizontal_distance(const Box& box, const View& v) {
  return (v.pose.translation() - box.centre()).head<2>().norm();
}

double turn_deg(const View& a, const View& b) {
  return Eigen::AngleAxisd(a.pose.linear().transpose() * b.pose.linear()).angle() * kRadToDeg;
}

int episode(const ViewConfig& c, int frame) { return static_cast<int>(std::floor(frame / c.frame_rate_hz / c.cut_episode_s)); }

// Largest rate of a drift of period T (scanner.hpp kDriftWobbleRad): 0.5 (2 pi / T) (1 + w / g).
double drift_rate(double period_s) { return 0.5 * (2 * std::numbers::pi / period_s) * (1 + kDriftWobbleRad / std::numbers::phi); }

// The orbit's angular speed: the walk speed at the middle distance.
double orbit_rate(const DistanceRange& d, const ViewConfig& c) { return c.walk_speed_mps / (0.5 * (d.min_m + d.max_m)); }

// Hand-derived bound of the eye's speed: tangential d_max * omega, radial (d_max - d_min) * rate(T_d),
// vertical (h_max - h_min) * rate(T_h).
double eye_speed(const DistanceRange& d, const ViewConfig& c) {
  return std::hypot(d.max_m * orbit_rate(d, c), (d.max_m - d.min_m) * drift_rate(c.distance_period_s),
                    (c.max_height_m - c.min_height_m) * drift_rate(c.height_period_s));
}

TEST(SimWalk, ConsecutiveFramesMoveByAboutTheWalkSpeedOverTheFrameRate) {
  const Box box = person_box();
  const ViewConfig c = walk_config();
  const DistanceRange d = distance_range(box, c);
  const double dt = 1.0 / c.frame_rate_hz;
  const double omega = orbit_rate(d, c);
  // For the defaults sqrt(0.814^2 + 0.483^2 + 0.363^2) = 1.01 m/s.
  const double v_max = eye_speed(d, c);
  ASSERT_NEAR(v_max, 1.014, 0.001);
  const std::vector<View> views = record(box, c, kSeed, 3000);
  double sum = 0, longest = 0, direction = 0;
  for (std::size_t i = 1; i < views.size(); ++i) {
    const Eigen::Vector3d a = views[i - 1].pose.translation() - box.centre(), b = views[i].pose.translation() - box.centre();
    const double step = (b - a).norm();
    sum += step;
    longest = std::max(longest, step);
    // The azimuth advances by exactly omega dt, always in the same direction.
    const double dphi = std::remainder(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x()), 2 * std::numbers::pi);
    ASSERT_NEAR(std::abs(dphi), omega * dt, 1e-9) << "frame " << i;
    if (i == 1) direction = dphi;
    ASSERT_GT(dphi * direction, 0.0) << "frame " << i;
  }
  const double mean = sum / static_cast<double>(views.size() - 1);
  EXPECT_LE(longest, v_max * dt);
  // The tangential part alone averages walk_speed / frame_rate (the mean distance is the mid one).
  EXPECT_GE(mean, 0.9 * c.walk_speed_mps * dt) << mean;
  EXPECT_LE(mean, 1.6 * c.walk_speed_mps * dt) << mean;
  EXPECT_EQ(views[30].time_s, 1.0);
}
// The aim point's largest speed: each axis sweeps target_spread * size at rate(T_axis).
double aim_speed(const Box& box, const ViewConfig& c) {
  const double ratio[3] = {1.0, std::pow(2.0, 0.25), std::sqrt(2.0)};  // scanner.hpp aim_period_s
  double sq = 0;
  for (int a = 0; a < 3; ++a) sq += std::pow(c.target_spread * box.size()[a] * drift_rate(c.aim_period_s * ratio[a]), 2);
  return std::sqrt(sq);
}

TEST(SimWalk, ConsecutiveFramesTurnBySmallAngles) {
  const Box box = person_box();
  const ViewConfig c = walk_config();
  const DistanceRange d = distance_range(box, c);
  const double dt = 1.0 / c.frame_rate_hz;
  const double omega = orbit_rate(d, c);
  const double v_eye = eye_speed(d, c);
  // Hand bound of the turn rate: the line of sight turns at most at (v_eye + v_aim) / |eye - aim|, and
  // the look-at frame (yaw, pitch) at that over cos(elevation); |eye - aim| cos(elevation) is at least
  // the horizontal distance minus the aim point's horizontal offset r. The roll adds its own rate.
  const double r = 0.5 * c.target_spread * box.size().head<2>().norm();
  const double roll_rate_deg = c.roll_sigma_deg * 2 * drift_rate(c.roll_period_s);
  const std::vector<View> views = record(box, c, kSeed, 3000);
  std::vector<double> turns;
  for (int i = 1; i < static_cast<int>(views.size()); ++i) {
    if (episode(c, i) != episode(c, i - 1)) continue;  // a cut episode may start: a deliberate turn
    const double h = std::min(horizontal_distance(box, views[i - 1]), horizontal_distance(box, views[i])) - v_eye * dt;
    const double bound_deg = ((v_eye + aim_speed(box, c)) / (h - r) * kRadToDeg + roll_rate_deg) * dt;
    const double turn = turn_deg(views[i - 1], views[i]);
    ASSERT_LE(turn, bound_deg) << "frame " << i;
    turns.push_back(turn);
  }
  std::sort(turns.begin(), turns.end());
  // Orbiting alone turns the camera by omega dt = 0.44 degrees a frame.
  EXPECT_GE(turns[turns.size() / 2], 0.8 * omega * dt * kRadToDeg);
  EXPECT_LE(turns[turns.size() / 2], 1.5 * omega * dt * kRadToDeg);
  EXPECT_LT(turns.back(), 2.0);  // a hand-held 30 Hz video, no jumps
}

TEST(SimWalk, FramesAreDeterministicAndIndependentOfTheOrder) {
  const Box box = person_box();
  const ViewConfig c = walk_config();
  constexpr int kFrames = 600;
  const std::vector<View> forward = record(box, c, kSeed, kFrames);
  std::vector<int> order(kFrames);
  for (int i = 0; i < kFrames; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(3));
  std::vector<View> shuffled(kFrames), parallel(kFrames);
  for (int i : order) shuffled[i] = walk_view(box, c, CameraIntrinsics::vga(), kSeed, i);
  tbb::parallel_for(0, kFrames, [&](int i) { parallel[i] = walk_view(box, c, CameraIntrinsics::vga(), kSeed, i); });
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_TRUE(forward[i].pose.matrix() == shuffled[i].pose.matrix()) << "frame " << i;
    ASSERT_TRUE(forward[i].pose.matrix() == parallel[i].pose.matrix()) << "frame " << i;
    ASSERT_EQ(forward[i].cut, parallel[i].cut);
  }
  // Another object's walk starts elsewhere.
  const View other = walk_view(box, c, CameraIntrinsics::vga(), kSeed + 1, 0);
  EXPECT_GT((other.pose.translation() - forward[0].pose.translation()).norm(), 1e-3);
}

TEST(SimWalk, DistanceHeightAndRollStayInTheirRangesAndSweepThem) {
  const Box box = person_box();
  ViewConfig c = walk_config();
  c.roll_sigma_deg = 10.0;  // clipped at max_roll_deg
  c.max_roll_deg = 4.0;
  const DistanceRange d = distance_range(box, c);
  ASSERT_DOUBLE_EQ(d.min_m, c.min_distance_m);  // the footprint (0.35 m + 0.3 m clearance) is smaller
  const std::vector<View> views = record(box, c, kSeed, 3000);
  double d_lo = 1e9, d_hi = 0, h_lo = 1e9, h_hi = 0, roll_hi = 0;
  for (const View& v : views) {
    const double dist = horizontal_distance(box, v), h = v.pose.translation().z();
    ASSERT_GE(dist, d.min_m - 1e-12);
    ASSERT_LE(dist, d.max_m + 1e-12);
    ASSERT_GE(h, c.min_height_m - 1e-12);
    ASSERT_LE(h, c.max_height_m + 1e-12);
    d_lo = std::min(d_lo, dist), d_hi = std::max(d_hi, dist), h_lo = std::min(h_lo, h), h_hi = std::max(h_hi, h);
    if (v.cut) continue;
    // Not cut: pose = look_at * Rz(roll), whose camera x axis is horizontal before the roll, so
    // the world heights of the camera's x and y axes are sin(roll) y_z and cos(roll) y_z (y_z < 0).
    const double roll = std::atan2(-v.pose.linear()(2, 0), -v.pose.linear()(2, 1)) * kRadToDeg;
    ASSERT_LE(std::abs(roll), c.max_roll_deg + 1e-9);
    roll_hi = std::max(roll_hi, std::abs(roll));
  }
  // 100 s: over four distance periods and five height periods, each sweeping its whole range.
  EXPECT_LT(d_lo, d.min_m + 0.05 * (d.max_m - d.min_m));
  EXPECT_GT(d_hi, d.max_m - 0.05 * (d.max_m - d.min_m));
  EXPECT_LT(h_lo, c.min_height_m + 0.05 * (c.max_height_m - c.min_height_m));
  EXPECT_GT(h_hi, c.max_height_m - 0.05 * (c.max_height_m - c.min_height_m));
  EXPECT_NEAR(roll_hi, c.max_roll_deg, 1e-9);  // clipped, and reached
}

TEST(SimWalk, CutEpisodesCoverTheCutFractionAndTurnTheCamera) {
  const Box box = person_box();
  const ViewConfig c = walk_config();
  constexpr int kFrames = 36000;  // 20 minutes: 400 episodes of 3 s
  const std::vector<View> views = record(box, c, kSeed, kFrames);
  int cut = 0, onsets = 0;
  // A cut turns the ray of a pixel within 12 % of an edge onto the aim point: at least
  // atan(0.38 * 480 / 525) = 19.1 degrees off the optical axis (the top or bottom edge of VGA),
  // less the turn of the walk itself in one frame (under 2 degrees).
  const CameraIntrinsics k = CameraIntrinsics::vga();
  const double min_cut_turn_deg = std::atan((0.5 - c.cut_border) * k.height / k.fy) * kRadToDeg - 2.0;
  for (int i = 0; i < kFrames; ++i) {
    cut += views[i].cut ? 1 : 0;
    if (i == 0 || episode(c, i) != episode(c, i - 1)) {
      if (i > 0 && views[i].cut && !views[i - 1].cut) {
        EXPECT_GE(turn_deg(views[i - 1], views[i]), min_cut_turn_deg) << "frame " << i;
        ++onsets;
      }
      continue;
    }
    ASSERT_EQ(views[i].cut, views[i - 1].cut) << "an episode is cut as a whole, frame " << i;
  }
  // 400 Bernoulli(0.25) episodes: standard deviation 0.022.
  EXPECT_NEAR(double(cut) / kFrames, c.cut_fraction, 0.066) << cut;
  EXPECT_GT(onsets, 40);
}

TEST(SimWalk, RejectsBadConfigAndNames) {
  ViewConfig c = walk_config();
  EXPECT_THROW(walk_view(person_box(), c, CameraIntrinsics::vga(), kSeed, -1), InputError);
  c.frame_rate_hz = 0;
  EXPECT_THROW(walk_view(person_box(), c, CameraIntrinsics::vga(), kSeed, 0), ConfigError);
  c = walk_config();
  c.cut_episode_s = std::nan("");
  EXPECT_THROW(c.validate_walk(), ConfigError);
  EXPECT_EQ(capture_from_string("walk"), Capture::Walk);
  EXPECT_EQ(to_string(capture_from_string("views")), "views");
  EXPECT_THROW(capture_from_string("run"), InputError);
}

TEST(SimWalk, ThePaperPresetWalksAtThirtyHertzInPngTheQuickAndViewsOnesDrawViewsAllAtVga) {
  const DatasetOptions paper = DatasetOptions::from_preset(DatasetPreset::Paper);
  EXPECT_EQ(paper.scan.views.capture, Capture::Walk);
  EXPECT_EQ(paper.scan.views.frame_rate_hz, 30.0);
  EXPECT_EQ(paper.scan.sensor.intrinsics.width, CameraIntrinsics::vga().width);
  EXPECT_EQ(paper.scan.sensor.intrinsics.height, CameraIntrinsics::vga().height);
  EXPECT_EQ(paper.format, ScanFormat::Png);
  EXPECT_EQ(paper.scans_per_class, 5000);
  EXPECT_EQ(paper.unknown_scans_per_class, 4000);
  const DatasetOptions quick = DatasetOptions::from_preset(DatasetPreset::Quick);
  EXPECT_EQ(quick.scan.views.capture, Capture::Views);
  EXPECT_EQ(quick.scan.sensor.intrinsics.width, CameraIntrinsics::vga().width);
  EXPECT_EQ(quick.format, ScanFormat::Pcd);
  EXPECT_EQ(quick.scans_per_class, 300);
  const DatasetOptions views = DatasetOptions::from_preset(preset_from_string("views"));
  EXPECT_EQ(views.scan.views.capture, Capture::Views);
  EXPECT_EQ(views.scan.sensor.intrinsics.width, CameraIntrinsics::vga().width);
  EXPECT_EQ(views.format, ScanFormat::Png);
  EXPECT_EQ(views.scans_per_class, 1000);
  EXPECT_EQ(views.unknown_scans_per_class, 1000);
  EXPECT_THROW(preset_from_string("video"), InputError);
}

// A box on the floor, scanned at QVGA (fast).
struct Rendered {
  Mesh mesh = test::box_mesh({-0.25f, -0.25f, 0.0f}, {0.25f, 0.25f, 1.0f});
  FolderScanJob job;
  explicit Rendered(const fs::path& folder) {
    job.folder = folder.string();
    job.views = 6;
    job.seed = 11;
    job.config.sensor.intrinsics = CameraIntrinsics::qvga();
    job.config.views = walk_config();
  }
};

TEST(SimWalk, FolderScansAreTheWalksFramesAndTheManifestSaysSo) {
  ironbag::test::TempDir dir("ironbag-walk");
  Rendered r(dir / "box");
  const FolderScanResult result = scan_into_folder(r.mesh, r.job);
  ASSERT_EQ(result.dropped, 0);
  const auto m = nlohmann::json::parse(ironbag::test::read_file(dir / "box" / "manifest.json"));
  EXPECT_EQ(m["capture"]["mode"], "walk");
  EXPECT_EQ(m["capture"]["frame_rate_hz"], 30.0);
  ASSERT_EQ(m["scans"].size(), 6u);
  for (int i = 0; i < 6; ++i) {
    const auto& s = m["scans"][i];
    const View v = walk_view(bounding_box(r.mesh), r.job.config.views, r.job.config.sensor.intrinsics, r.job.seed, i);
    EXPECT_EQ(s["file"], scan_stem(i) + ".pcd");
    EXPECT_DOUBLE_EQ(s["time_s"].get<double>(), i / 30.0);
    EXPECT_EQ(s["attempts"], 1);
    EXPECT_EQ(s["seed"].get<std::uint64_t>(), hash_combine(r.job.seed, i));
    const auto& p = s["camera_to_world"]["position_m"];
    for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(p[a].get<double>(), v.pose.translation()[a]) << "scan " << i;
    const Eigen::Quaterniond q(v.pose.linear());
    const auto& w = s["camera_to_world"]["rotation_wxyz"];
    EXPECT_DOUBLE_EQ(w[0].get<double>(), q.w());
    EXPECT_DOUBLE_EQ(w[3].get<double>(), q.z());
  }
}

TEST(SimWalk, AFrameWithTooFewPointsIsDroppedNotRedrawn) {
  ironbag::test::TempDir dir("ironbag-walk");
  Rendered r(dir / "box");
  r.job.config.min_points = 1'000'000;  // more than QVGA has pixels: every frame is too small
  const Raycaster raycaster(r.mesh);
  const Scene scene{&raycaster, bounding_box(r.mesh), true, 0.0};
  const Scan walk = scan_recording(scene, r.job.config, r.job.seed, 4);
  EXPECT_EQ(walk.attempts, 1);
  EXPECT_TRUE(walk.view.pose.matrix() ==
              walk_view(scene.object_box, r.job.config.views, r.job.config.sensor.intrinsics, r.job.seed, 4).pose.matrix());
  ScanConfig views = r.job.config;
  views.views.capture = Capture::Views;
  EXPECT_EQ(scan_recording(scene, views, r.job.seed, 4).attempts, views.max_attempts);  // views are redrawn
  const FolderScanResult result = scan_into_folder(r.mesh, r.job);
  EXPECT_EQ(result.dropped, r.job.views);
  EXPECT_TRUE(result.points.empty());
}

TEST(SimWalk, ScanCommandTakesCaptureAndFrameRate) {
  ironbag::test::TempDir dir("ironbag-walk");
  ironbag::test::write_file(dir / "box.obj", "v -1 0 -1\nv 1 0 -1\nv 1 2 -1\nv -1 2 -1\nv -1 0 1\nv 1 0 1\nv 1 2 1\nv -1 2 1\n"
                                             "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
  const std::string base = ironbag::test::cli_path().string() + " scan --mesh " + (dir / "box.obj").string() +
                            " --size-cm 50 50 90 --views 3 --resolution qvga --quiet --out " + (dir / "out").string();
  const auto ok = ironbag::test::run_command(base + " --capture walk --frame-rate 15");
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ok.out.find("capture: walk at 15 Hz"), std::string::npos) << ok.out;
  const auto m = nlohmann::json::parse(ironbag::test::read_file(dir / "out" / "manifest.json"));
  EXPECT_EQ(m["capture"]["frame_rate_hz"], 15.0);
  EXPECT_DOUBLE_EQ(m["scans"][2]["time_s"].get<double>(), 2 / 15.0);
  EXPECT_NE(ironbag::test::run_command(base + " --capture run").status, 0);
}

}  // namespace
}  // namespace ironbag::sim
