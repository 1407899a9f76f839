// A small end-to-end scan through the real povray binary: the step block on a 96 x 128 sensor,
// two passes of three frames.

#include "pipeline/scan_job.h"

#include <unistd.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cloud/ply_io.h"
#include "core/error.h"
#include "image_proc/sensor_model.h"
#include "pipeline/image_stream.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;

const fs::path kConfig = test::SourceDir() / "tests/pipeline/data/small_step.yaml";

class ScanJobTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test in its own process, possibly in parallel: one folder per process.
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("povscan_test_scan_job_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    ScanOptions opt;
    opt.progress = false;
    opt.observers.push_back(&recorder_);
    const ScanSummary s = RunScan(LoadSceneConfig(kConfig), *dir_, opt);
    render_ = new RenderSummary(s.render);
    summary_ = new ReconstructSummary(s.reconstruct);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete render_;
    delete summary_;
    delete dir_;
  }
  static fs::path* dir_;
  static RenderSummary* render_;
  static ReconstructSummary* summary_;
  // Every event of the scan, in order: kind and image (or frame) index.
  struct Recorder : ScanObserver {
    std::vector<std::pair<char, int>> seen;
    void OnScanStarted(const ScanStartedEvent&) override { seen.push_back({'S', -1}); }
    void OnFramePlanned(const FramePlannedEvent& e) override {
      seen.push_back({'F', e.frame.index});
    }
    void OnPassStarted(const PassStartedEvent& e) override { seen.push_back({'P', e.pass}); }
    void OnImageRendered(const ImageRenderedEvent& e) override { seen.push_back({'R', e.image}); }
    void OnProfileExtracted(const ProfileExtractedEvent& e) override {
      seen.push_back({'E', e.image});
    }
    void OnPointsAdded(const PointsAddedEvent& e) override {
      seen.push_back({'A', e.image});
      points += e.points.size();
      EXPECT_EQ(e.totals.points, points);
    }
    void OnDone(const DoneEvent&) override { seen.push_back({'D', -1}); }
    size_t points{0};
  };
  static Recorder recorder_;
};
ScanJobTest::Recorder ScanJobTest::recorder_;
fs::path* ScanJobTest::dir_ = nullptr;
RenderSummary* ScanJobTest::render_ = nullptr;
ReconstructSummary* ScanJobTest::summary_ = nullptr;

TEST_F(ScanJobTest, RendersEveryFrameAndCamera) {
  EXPECT_EQ(render_->frames, 6);
  EXPECT_EQ(render_->images, 12);
  EXPECT_EQ(render_->stats.rendered, 12);
  for (int f = 0; f < 6; ++f)
    for (int c = 0; c < 2; ++c) {
      char name[32];
      std::snprintf(name, sizeof(name), "f%06d_cam%d", f, c);
      EXPECT_TRUE(fs::exists(*dir_ / "images" / (std::string(name) + ".png"))) << name;
      EXPECT_TRUE(fs::exists(*dir_ / "scenes" / (std::string(name) + ".pov"))) << name;
    }
  // The window of interest is a band of the 128 rows, not all of them.
  for (const auto& r : render_->window.rows) {
    EXPECT_GT(r[0], 0);
    EXPECT_LT(r[1], 127);
  }
  EXPECT_GT(render_->window.max_frame_rate_hz, 100);
}

TEST_F(ScanJobTest, CloudMatchesTheTruth) {
  EXPECT_GT(summary_->points, 6 * 2 * 60u);
  EXPECT_GT(summary_->points_per_camera[0], 0u);
  EXPECT_GT(summary_->points_per_camera[1], 0u);
  EXPECT_LT(summary_->errors.rms_mm, 0.031);  // the paper's probe accuracy
  EXPECT_EQ(summary_->errors.outliers, 0u);
  EXPECT_EQ(summary_->stripe.false_detections, 0u);
  EXPECT_EQ(summary_->stripe.wrong, 0u);
  EXPECT_GT(summary_->stripe.truth_unmeasurable, 0u);  // the wall's shadow
  const cloud::PointCloud cloud = cloud::ReadPly(*dir_ / "cloud.ply");
  EXPECT_EQ(cloud.size(), summary_->points);
}

TEST_F(ScanJobTest, ShadowBehindTheWallIsMissing) {
  // Pass 0 has O at x = -7, 150 mm above the wall top (z = 50): the shadow on the floor spans
  // x in [-7 - 13 * 190 / 150, -20] = [-23.5, -20]. Pass 1 (x = 37) does not see that floor.
  const cloud::PointCloud cloud = cloud::ReadPly(*dir_ / "cloud.ply");
  int in_shadow = 0, floor_before = 0, top = 0;
  for (const auto& q : cloud) {
    const bool floor = std::abs(q.p_W.z() - 10) < 0.5;
    if (floor && q.p_W.x() > -23.3 && q.p_W.x() < -20) ++in_shadow;
    if (floor && q.p_W.x() < -24) ++floor_before;
    if (std::abs(q.p_W.z() - 50) < 0.5) ++top;
  }
  EXPECT_EQ(in_shadow, 0);
  EXPECT_GT(floor_before, 20);
  EXPECT_GT(top, 100);
}

TEST_F(ScanJobTest, ReportHasTheFigures) {
  std::ifstream in(*dir_ / "report.json");
  const std::string r((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* key : {"\"frames\": 6",
                          "\"images\": 12",
                          "\"points\"",
                          "\"render_seconds\"",
                          "\"reconstruct_seconds\"",
                          "\"ground_truth\"",
                          "\"rms_mm\"",
                          "\"p95_mm\"",
                          "\"max_mm\"",
                          "\"outliers\""})
    EXPECT_NE(r.find(key), std::string::npos) << key;
}

TEST_F(ScanJobTest, ReportSetsRenderingAgainstPovRaysFloor) {
  std::ifstream in(*dir_ / "report.json");
  const auto render = nlohmann::json::parse(in).at("render");
  const double cpu = render.at("cpu_s"), floor = render.at("floor_s");
  EXPECT_GT(floor, 0);
  EXPECT_LT(floor, cpu);  // parse + trace over the cores is less than all of povray's CPU
  EXPECT_GT(render.at("images_per_s").get<double>(), 0);
}

// The events come in data-flow order: the start, every frame planned, then for each image in
// index order its profile and then its points (each image after it was rendered; the render of
// later images goes on meanwhile), passes announced at their first frame, and the end.
TEST_F(ScanJobTest, EventsFollowTheDataFlow) {
  const auto& seen = recorder_.seen;
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front().first, 'S');
  EXPECT_EQ(seen.back().first, 'D');
  for (int f = 0; f < 6; ++f) EXPECT_EQ(seen[1 + f], std::make_pair('F', f));
  std::vector<bool> rendered(12, false);
  int next_image = 0;
  std::vector<int> passes;
  for (size_t k = 7; k + 1 < seen.size(); ++k) {
    const auto [kind, i] = seen[k];
    if (kind == 'R') rendered.at(i) = true;
    if (kind == 'P') passes.push_back(i);
    if (kind == 'E') {
      EXPECT_EQ(i, next_image) << "profiles in image order";
      EXPECT_TRUE(rendered.at(i)) << "image " << i << " extracted before it was rendered";
      // Its points come next (other images' render events may come in between).
      size_t n = k + 1;
      while (n < seen.size() && seen[n].first == 'R') ++n;
      ASSERT_LT(n, seen.size());
      EXPECT_EQ(seen[n], std::make_pair('A', i)) << "its points after its profile";
      ++next_image;
    }
  }
  EXPECT_EQ(next_image, 12);
  EXPECT_EQ(passes, (std::vector<int>{0, 1}));
  EXPECT_EQ(recorder_.points, summary_->points);
}

// Reconstructing the folder the stream wrote gives the same cloud, byte for byte.
TEST_F(ScanJobTest, ReconstructReproducesTheStreamedCloud) {
  std::ifstream a(*dir_ / "cloud.ply", std::ios::binary);
  const std::string streamed((std::istreambuf_iterator<char>(a)), {});
  ScanOptions opt;
  opt.progress = false;
  const ReconstructSummary again = ReconstructScan(*dir_, opt);
  std::ifstream b(*dir_ / "cloud.ply", std::ios::binary);
  const std::string rebuilt((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(rebuilt, streamed);
  EXPECT_EQ(again.points, summary_->points);
  EXPECT_EQ(again.errors.rms_mm, summary_->errors.rms_mm);
  ASSERT_TRUE(again.coverage);
  EXPECT_EQ(again.coverage->covered, summary_->coverage->covered);
}

// A damaged folder is refused naming the image, and the cloud already there is kept: never a
// silently smaller cloud.
TEST_F(ScanJobTest, DamagedImagesAreNamed) {
  const fs::path copy =
      fs::temp_directory_path() / ("povscan_test_damaged_" + std::to_string(getpid())) / "scan";
  auto check = [&](const std::string& what,
                   const std::function<void(const fs::path&)>& damage,
                   const std::string& message) {
    fs::remove_all(copy);
    fs::create_directories(copy.parent_path());
    fs::copy(*dir_, copy, fs::copy_options::recursive);
    // The session names its config by absolute path: the copy reads the same inputs.
    const fs::path image = copy / "images" / "f000003_cam1.png";
    damage(image);
    std::ifstream before(copy / "cloud.ply", std::ios::binary);
    const std::string cloud_before((std::istreambuf_iterator<char>(before)), {});
    ScanOptions opt;
    opt.progress = false;
    try {
      ReconstructScan(copy, opt);
      ADD_FAILURE() << what << ": no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(image.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
    std::ifstream after(copy / "cloud.ply", std::ios::binary);
    EXPECT_EQ(std::string((std::istreambuf_iterator<char>(after)), {}), cloud_before) << what;
  };
  check(
      "missing", [](const fs::path& p) { fs::remove(p); }, "image missing");
  check(
      "truncated",
      [](const fs::path& p) { fs::resize_file(p, fs::file_size(p) / 2); },
      "unreadable");
  check(
      "wrong size",
      [](const fs::path& p) { cv::imwrite(p.string(), cv::Mat(10, 20, CV_16UC1, 0.0)); },
      "is 20 x 10 px but camera");
  fs::remove_all(copy.parent_path());
}

// However the images arrive, their results are delivered in image order.
TEST_F(ScanJobTest, ImagesPushedOutOfOrderAreDeliveredInOrder) {
  const ScanSession s = ReadSession(*dir_);
  const SceneConfig c = LoadSceneConfig(s.config);
  const RayCaster truth(c.workpiece);
  const ImageContext ctx = MakeImageContext(c, s, *dir_, &truth);
  ScanEvents events;
  Recorder r;
  events.Subscribe(&r);
  ScanTotals totals;
  {
    ImageStream stream(ctx, &events, &totals, 3);
    for (int i = 11; i >= 0; --i) stream.Push(i);
    stream.Finish();
  }
  std::vector<int> added;
  for (const auto& [kind, i] : r.seen)
    if (kind == 'A') added.push_back(i);
  EXPECT_EQ(added, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}));
  EXPECT_EQ(totals.points, summary_->points);
  EXPECT_EQ(totals.images_done, 12);
}

TEST_F(ScanJobTest, RerunReusesEveryImage) {
  ScanOptions opt;
  opt.progress = false;
  const RenderSummary again = RenderScan(LoadSceneConfig(kConfig), *dir_, opt);
  EXPECT_EQ(again.stats.rendered, 0);
  EXPECT_EQ(again.stats.reused, 12);
}

TEST_F(ScanJobTest, EveryExtractorFindsTheStripe) {
  // This small sensor has a fifth of the paper probe's depth resolution (about 1.6 mm/px here),
  // so its mm figures are not the paper's; the stripe error in pixels is what carries over.
  for (auto m : {image_proc::ExtractorMethod::kCentreOfGravity,
                 image_proc::ExtractorMethod::kGaussian3,
                 image_proc::ExtractorMethod::kOGorman}) {
    ScanOptions opt;
    opt.progress = false;
    opt.extractor = m;
    const ReconstructSummary s = ReconstructScan(*dir_, opt);
    EXPECT_EQ(s.extractor, image_proc::MethodName(m));
    EXPECT_LT(s.stripe.RmsPx(), 0.03) << s.extractor;
    EXPECT_LT(s.errors.rms_mm, 0.06) << s.extractor;
    EXPECT_EQ(s.errors.outliers, 0u) << s.extractor;
    EXPECT_EQ(s.stripe.false_detections, 0u) << s.extractor;
    EXPECT_GT(s.points, summary_->points * 9 / 10) << s.extractor;
  }
}

TEST(ScanJobErrors, TooFastForTheWindowIsRefused) {
  const auto dir = test::TempDir("fast");
  std::ifstream in(kConfig);
  std::string y((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  y.replace(y.find("frame_rate: 25"), 14, "frame_rate: 400");
  y.replace(y.find("small_probe.yaml"), 16, (kConfig.parent_path() / "small_probe.yaml").string());
  std::ofstream(dir / "fast.yaml") << y;
  try {
    RenderScan(LoadSceneConfig(dir / "fast.yaml"), dir / "out", ScanOptions{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scan.frame_rate"), std::string::npos) << e.what();
  }
}

TEST(ScanNotesTest, SaysWhatTheConfigurationCannotDeliver) {
  SceneConfig c = LoadSceneConfig(test::SourceDir() / "examples/step_block.yaml");
  const RayCaster truth(c.workpiece);
  const auto [z_top, z_low] = RegionHeights(c, truth);
  ASSERT_DOUBLE_EQ(z_top, 50);
  ASSERT_DOUBLE_EQ(z_low, 10);
  // The default demo: 0.5 mm between profiles, the floor at 190 mm (inside 242 mm).
  EXPECT_TRUE(ScanNotes(c, z_top, z_low).empty());

  // 1.25 mm between profiles: a sample between two of them is more than 0.6 mm from a point.
  c.scan.speed_mm_s = 125;
  auto notes = ScanNotes(c, z_top, z_low);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("profiles 1.25 mm apart"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find("coverage tolerance (0.3 mm)"), std::string::npos) << notes[0];
  // A looser tolerance accepts the same scan.
  c.coverage.tolerance_mm = 0.7;
  EXPECT_TRUE(ScanNotes(c, z_top, z_low).empty());
  // An adaptive scan is judged by its stage-2 speed.
  c.coverage.tolerance_mm = 0.3;
  c.scan.pattern = robot::ScanPattern::kAdaptive;
  c.adaptive.stage2_speed_mm_s = 50;
  EXPECT_TRUE(ScanNotes(c, z_top, z_low).empty());
  // Stage-2 passes with their own windows hold the spacing the tolerance needs; fixed ones not.
  c.adaptive.stage2_speed_mm_s = 125;
  EXPECT_TRUE(ScanNotes(c, z_top, z_low).empty());
  c.adaptive.pass_timing = planner::PassTiming::kFixed;
  EXPECT_EQ(ScanNotes(c, z_top, z_low).size(), 1u);
  c.adaptive.stage2_speed_mm_s = 50;

  // At standoff 220 mm the range (242 mm) ends at z = 50 + 220 - 242 = 28: the floor is lost.
  c.scan.standoff_mm = 220;
  notes = ScanNotes(c, z_top, z_low);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("ends at z 28 mm"), std::string::npos) << notes[0];
}

TEST(ScanJobErrors, ReconstructWithoutRenderSaysWhatToDo) {
  const auto dir = test::TempDir("empty");
  try {
    ReconstructScan(dir, ScanOptions{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("povscan render"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace povscan::pipeline

namespace povscan::pipeline {
namespace {

TEST(ScanJobSensorTest, SensorModelImagesAreKeptAndNoiseCostsAccuracy) {
  const auto dir = test::TempDir("sensor");
  std::ifstream in(kConfig);
  std::string y((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  y.replace(y.find("small_probe.yaml"), 16, (kConfig.parent_path() / "small_probe.yaml").string());
  std::ofstream(dir / "ideal.yaml") << y;
  std::ofstream(dir / "noisy.yaml") << y << "sensor: { preset: industrial_cmos }\n";
  ScanOptions opt;
  opt.progress = false;
  RenderScan(LoadSceneConfig(dir / "ideal.yaml"), dir / "ideal", opt);
  RenderScan(LoadSceneConfig(dir / "noisy.yaml"), dir / "noisy", opt);
  const auto ideal = ReconstructScan(dir / "ideal", opt);
  const auto noisy = ReconstructScan(dir / "noisy", opt);
  EXPECT_FALSE(fs::exists(dir / "ideal/sensor"));
  int bits = 0;
  const cv::Mat dn = image_proc::ReadDigitalImage(dir / "noisy/sensor/f000000_cam0.tif", &bits);
  EXPECT_EQ(bits, 10);
  double max_dn = 0;
  cv::minMaxLoc(dn, nullptr, &max_dn);
  EXPECT_LE(max_dn, 1023);
  EXPECT_GT(max_dn, 100);
  EXPECT_GT(noisy.points, ideal.points * 9 / 10);
  EXPECT_GT(noisy.stripe.RmsPx(), ideal.stripe.RmsPx());  // noise costs accuracy
  EXPECT_LT(noisy.stripe.RmsPx(), 0.3);
}

nlohmann::json ReadJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

std::string ReadFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The robust reconstruction (docs/robust.md) on a small noisy render: every rejection is counted
// by reason in report.json, judged by the truth, and written to rejected.ply with its reason; off,
// neither appears, and the filter removes outliers the plain reconstruction keeps.
TEST(ScanJobSensorTest, RobustRejectionsAreReportedAndWritten) {
  const auto dir = test::TempDir("robust");
  const fs::path config = test::SourceDir() / "tests/pipeline/data/small_step_noisy.yaml";
  ScanOptions opt;
  opt.progress = false;
  RenderScan(LoadSceneConfig(config), dir, opt);
  opt.robust = false;
  const ReconstructSummary plain = ReconstructScan(dir, opt);
  EXPECT_FALSE(fs::exists(dir / "rejected.ply"));
  EXPECT_FALSE(ReadJson(dir / "report.json").at("robust").at("enabled").get<bool>());
  opt.robust.reset();  // the default: on
  const ReconstructSummary robust = ReconstructScan(dir, opt);
  const auto report = ReadJson(dir / "report.json");
  const auto& rb = report.at("robust");
  ASSERT_TRUE(rb.at("enabled").get<bool>());
  size_t sum = 0, right = 0;
  for (const auto& [reason, r] : rb.at("by_reason").items()) {
    sum += r.at("points").get<size_t>();
    right += r.at("true_outliers").get<size_t>();
    EXPECT_EQ(r.at("true_outliers").get<size_t>() + r.at("good_lost").get<size_t>(),
              r.at("points").get<size_t>())
        << reason;
  }
  EXPECT_GT(sum, 0u);
  for (const char* reason : {"laser_shadow", "shoulder", "free_space"})
    EXPECT_TRUE(rb.at("by_reason").contains(reason)) << reason;
  EXPECT_TRUE(rb.contains("reselected"));
  EXPECT_EQ(rb.at("rejected").get<size_t>(), sum);
  EXPECT_EQ(rb.at("true_outliers_removed").get<size_t>(), right);
  EXPECT_EQ(rb.at("outliers_kept").get<size_t>(), robust.errors.outliers);
  const auto rejected = ReadFile(dir / "rejected.ply");
  EXPECT_NE(rejected.find("element vertex " + std::to_string(sum) + "\n"), std::string::npos);
  EXPECT_NE(rejected.find("property uchar reason\nproperty float error\n"), std::string::npos);
  EXPECT_GT(plain.errors.outliers, 0u);  // the noisy step's edges give the plain one outliers
  EXPECT_LT(robust.errors.outliers, plain.errors.outliers);
  EXPECT_LT(robust.errors.rms_mm, plain.errors.rms_mm);
}

}  // namespace
}  // namespace povscan::pipeline

namespace povscan::pipeline {
namespace {

// A polished wall beside the sheet (tests/pipeline/data/small_mirror.yaml): the scan's truth
// expects the ghost in the columns where the camera on the sheet's side sees the stripe mirrored,
// and report.json says so; the brighter direct stripe is what the extractor takes, so no detection
// is a ghost's. The same scene with a diffuse wall expects none.
TEST(ScanJobMirrorTest, GhostsAreExpectedAndReported) {
  const fs::path config = test::SourceDir() / "tests/pipeline/data/small_mirror.yaml";
  const auto dir = test::TempDir("mirror");
  ScanOptions opt;
  opt.progress = false;
  const ScanSummary s = RunScan(LoadSceneConfig(config), dir / "shiny", opt);
  const auto stripe = ReadJson(dir / "shiny/report.json").at("stripe");
  const size_t columns = LoadSceneConfig(config).probe.cameras[0].width;
  EXPECT_EQ(stripe.at("ghost_columns").get<size_t>(), columns);
  EXPECT_EQ(stripe.at("ghost_detections").get<size_t>(), 0u);
  EXPECT_EQ(stripe.at("matched").get<size_t>(), stripe.at("detected").get<size_t>());
  EXPECT_EQ(s.reconstruct.stripe.ghost_columns, columns);
  std::ifstream in(config);
  std::string y((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  y.replace(y.find("reflection: 0.6"), 15, "reflection: 0");
  y.replace(y.find("small_probe.yaml"), 16, (config.parent_path() / "small_probe.yaml").string());
  std::ofstream(dir / "diffuse.yaml") << y;
  RunScan(LoadSceneConfig(dir / "diffuse.yaml"), dir / "diffuse", opt);
  EXPECT_EQ(ReadJson(dir / "diffuse/report.json").at("stripe").at("ghost_columns").get<size_t>(),
            0u);
}

// The rotary table: the probe's frames are taken relative to the turned part, and the cloud is
// in the table frame (the world at angle 0), so both views land on the part where they belong.
TEST(ScanJobTableTest, TurnedViewsLandOnThePart) {
  const auto dir = test::TempDir("table");
  const fs::path config = test::SourceDir() / "tests/pipeline/data/small_table.yaml";
  ScanOptions opt;
  opt.progress = false;
  const RenderSummary r = RenderScan(LoadSceneConfig(config), dir, opt);
  ASSERT_EQ(r.frames, 12);
  const ReconstructSummary s = ReconstructScan(dir, opt);
  EXPECT_LT(s.errors.rms_mm, 0.06);
  EXPECT_EQ(s.errors.outliers, 0u);
  // At 0 deg the line runs across x over y in [-2, 2]; at 90 deg the same world line lies on
  // the part along y_T (p_T = Rz(-90) p_W).
  const cloud::PointCloud cloud = cloud::ReadPly(dir / "cloud.ply");
  double y0_max = 0, x90_max = 0, y90_min = 1e9, y90_max = -1e9;
  int n0 = 0, n90 = 0;
  for (const auto& p : cloud) {
    if (r.plan.frames[p.frame].table_deg == 0) {
      ++n0;
      y0_max = std::max(y0_max, std::abs(p.p_W.y()));
    } else {
      ++n90;
      x90_max = std::max(x90_max, std::abs(p.p_W.x()));
      y90_min = std::min(y90_min, p.p_W.y());
      y90_max = std::max(y90_max, p.p_W.y());
    }
  }
  EXPECT_GT(n0, 100);
  EXPECT_GT(n90, 100);
  EXPECT_LT(y0_max, 2.5);
  EXPECT_LT(x90_max, 2.5);
  EXPECT_LT(y90_min, -55);
  EXPECT_GT(y90_max, 25);
  // The table is in the collision world: the report names the closest obstacle.
  EXPECT_GT(r.clearance.closest.distance_mm, 5);
}

}  // namespace
}  // namespace povscan::pipeline
