// povscan dataset end to end through the real povray binary (the step block on a 96 x 128 sensor
// through the default sensor model, two passes of three frames), and povscan score on it: the
// built-in extractor's own profiles, scored from the files, give the figures the scan and
// validate's metrics give in memory.

#include "pipeline/dataset_job.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cloud/stripe_score.h"
#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;

const fs::path kConfig = test::SourceDir() / "tests/pipeline/data/small_step_noisy.yaml";

// validate's metrics of every image, from the extractor's profile and the truth in memory,
// triangulated with the scene's true probe.
struct ValidateScore : ScanObserver {
  const Probe* probe{nullptr};
  cloud::StripeScore score;
  void OnProfileExtracted(const ProfileExtractedEvent& e) override {
    score.Add(cloud::ScoreStripe(e.profile, e.truth, *probe, e.info.camera, {}));
  }
};

class DatasetJobTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("povscan_test_dataset_job_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    config_ = new SceneConfig(LoadSceneConfig(kConfig));
    validate_.probe = &config_->probe;
    ScanOptions opt;
    opt.progress = false;
    opt.html_report = false;
    opt.observers.push_back(&validate_);
    summary_ = new DatasetSummary(RunDataset(*config_, *dir_, opt));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete summary_;
    delete config_;
    delete dir_;
  }
  static nlohmann::json Json(const fs::path& file) {
    std::ifstream in(file);
    return nlohmann::json::parse(in);
  }
  static size_t Lines(const fs::path& file) {
    std::ifstream in(file);
    size_t n = 0;
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  }
  static fs::path* dir_;
  static SceneConfig* config_;
  static DatasetSummary* summary_;
  static ValidateScore validate_;
};
fs::path* DatasetJobTest::dir_ = nullptr;
SceneConfig* DatasetJobTest::config_ = nullptr;
DatasetSummary* DatasetJobTest::summary_ = nullptr;
ValidateScore DatasetJobTest::validate_;

TEST_F(DatasetJobTest, ScoringTheExtractorsOwnProfilesReproducesValidateAndScan) {
  const fs::path out = *dir_ / "score";
  const auto s = ScoreProfileFile(*dir_, *dir_ / "extractor_profiles.csv", out);
  const cloud::StripeScore& v = validate_.score;
  ASSERT_GT(v.err_px.size(), 500u);
  EXPECT_EQ(s.all.truth_valid, v.truth_valid);
  EXPECT_EQ(s.all.detected, v.detected);
  EXPECT_EQ(s.all.false_detections, v.false_detections);
  EXPECT_EQ(s.all.missed, v.missed);
  EXPECT_NEAR(s.all.BiasPx(), v.BiasPx(), 1e-6);
  EXPECT_NEAR(s.all.RmsPx(), v.RmsPx(), 1e-6);
  EXPECT_NEAR(s.all.P99Px(), v.P99Px(), 1e-6);
  EXPECT_NEAR(s.all.RmsMm(), v.RmsMm(), 1e-6);
  EXPECT_NEAR(s.all.FalseRate(), v.FalseRate(), 1e-6);
  EXPECT_NEAR(s.all.DropoutRate(), v.DropoutRate(), 1e-6);
  EXPECT_GT(v.RmsPx(), 0);  // the sensor's noise: not a trivial zero
  // The scan's own report.json, and the score's files.
  const auto report = Json(*dir_ / "report.json")["stripe"];
  const auto score = Json(out / "score.json");
  for (const char* k : {"matched", "false_detections", "wrong", "missed", "detected"})
    EXPECT_EQ(score["scan"][k], report[k]) << k;
  EXPECT_EQ(score["scan"]["truth_valid"], report["truth_valid_columns"]);
  for (const char* k : {"rms_px", "bias_px"})
    EXPECT_NEAR(score["scan"][k].get<double>(), report[k].get<double>(), 1e-6) << k;
  EXPECT_NEAR(score["all"]["rms_mm"].get<double>(), v.RmsMm(), 1e-6);
  EXPECT_TRUE(fs::exists(out / "score.md"));
  // Every valid-truth column is in the valid class; the classes add up to every column.
  EXPECT_EQ(s.by_flag[0].truth_valid, s.all.truth_valid);
  size_t columns = 0;
  for (size_t n : s.columns_by_flag) columns += n;
  EXPECT_EQ(columns, s.columns);
}

TEST_F(DatasetJobTest, WritesEveryFileOfTheDataset) {
  const auto& m = summary_->manifest;
  EXPECT_EQ(m.frames, 6);
  EXPECT_EQ(m.images, 12);
  EXPECT_TRUE(m.sensor_model);
  EXPECT_EQ(m.bit_depth, 10);
  EXPECT_EQ(summary_->columns, 12u * 96);
  EXPECT_EQ(Lines(*dir_ / "truth.csv"), 1 + 12u * 96);
  EXPECT_EQ(Lines(*dir_ / "crossings.csv"), 1 + summary_->crossings);
  // Columns that meet the surface more than once (about the step) list every crossing.
  EXPECT_GT(summary_->crossings, summary_->columns);
  EXPECT_EQ(Lines(*dir_ / "poses.csv"), 7u);
  EXPECT_EQ(Lines(*dir_ / "extractor_profiles.csv"), 1 + 12u * 96);
  const auto images = dataset::ReadImages(*dir_ / "images.csv");
  ASSERT_EQ(images.size(), 12u);
  for (const auto& im : images) {
    EXPECT_TRUE(fs::exists(*dir_ / im.render)) << im.render;
    EXPECT_TRUE(fs::exists(*dir_ / im.digital)) << im.digital;
    EXPECT_EQ(im.noise_seed, static_cast<uint64_t>(im.image) + 1);
  }
  // The truth's valid points lie in the laser plane of their frame's pose.
  const auto truth = dataset::OpenDataset(*dir_);
  const ScanSession session = ReadSession(*dir_);
  size_t valid = 0;
  for (const auto& im : truth.images)
    for (const auto& column : truth.crossings[im.image])
      for (const auto& c : column) {
        if (c.flag != cloud::TruthFlag::kValid) continue;
        ++valid;
        const RigidTransform X_WP = session.frames[im.frame].X_TP();
        EXPECT_NEAR((X_WP.inverse() * c.p_W).y(), 0, 1e-6);
        break;
      }
  EXPECT_GT(valid, 0u);
}

TEST_F(DatasetJobTest, TheScansCloudScoresAsItsGroundTruthSays) {
  const auto s = ScoreCloudFile(*dir_, *dir_ / "cloud.ply", *dir_ / "cloud_score");
  const auto& scan = summary_->scan.reconstruct;
  EXPECT_EQ(s.points, scan.points);
  // The distance to the surface's plane is at most the along-ray error the scan measures.
  EXPECT_LE(s.errors.rms_mm, scan.errors.rms_mm * 1.01 + 1e-4);
  EXPECT_GT(s.Coverage(), 0.5);
}

TEST_F(DatasetJobTest, RerunReusesTheImagesAndGivesTheSameTruth) {
  std::ifstream a(*dir_ / "truth.csv");
  const std::string before((std::istreambuf_iterator<char>(a)), {});
  ScanOptions opt;
  opt.progress = false;
  opt.html_report = false;
  const auto again = RunDataset(*config_, *dir_, opt);
  EXPECT_EQ(again.scan.render.stats.rendered, 0);
  std::ifstream b(*dir_ / "truth.csv");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(b)), {}), before);
}

// A floor and a polished wall beside the sheet (the ScanJobMirrorTest scene): ghosts.csv holds
// the ghosts the scan expected, dataset.yaml counts them, and score names a detection at one.
TEST(DatasetJobMirrorTest, GhostsAreInTheTruthAndScoreNamesDetectionsAtThem) {
  const fs::path config = test::SourceDir() / "tests/pipeline/data/small_mirror.yaml";
  const fs::path dir = test::TempDir("dataset_mirror");
  ScanOptions opt;
  opt.progress = false;
  opt.html_report = false;
  const DatasetSummary d = RunDataset(LoadSceneConfig(config), dir, opt);
  const auto& stripe = d.scan.reconstruct.stripe;
  ASSERT_GT(stripe.ghost_columns, 0u);
  EXPECT_GE(d.ghosts, stripe.ghost_columns);
  EXPECT_EQ(d.manifest.ghosts, d.ghosts);
  EXPECT_EQ(dataset::ReadManifest(dir / "dataset.yaml").ghosts, d.ghosts);
  const auto truth = dataset::OpenDataset(dir);
  // The extractor's own profiles score as the scan compared them: no detection is a ghost's.
  const auto own = ScoreProfileFile(dir, dir / "extractor_profiles.csv", dir / "score");
  EXPECT_EQ(own.comparison.ghost_columns, stripe.ghost_columns);
  EXPECT_EQ(own.comparison.ghost_detections, stripe.ghost_detections);
  EXPECT_EQ(own.comparison.ghost_detections, 0u);
  // A method that took the ghost in every column where one is expected (and found nothing
  // elsewhere): every one of its detections is named a ghost's.
  std::string csv = "image,column,row\n";
  size_t planted = 0;
  for (size_t i = 0; i < truth.ghosts.size(); ++i)
    for (size_t u = 0; u < truth.ghosts[i].size(); ++u)
      if (!truth.ghosts[i][u].empty()) {
        csv += Str(i, ',', u, ',', truth.ghosts[i][u][0].v, '\n');
        ++planted;
      }
  EXPECT_EQ(planted, stripe.ghost_columns);
  std::ofstream(dir / "ghost_taker.csv") << csv;
  const auto taker = ScoreProfileFile(dir, dir / "ghost_taker.csv", dir / "score_taker");
  EXPECT_EQ(taker.comparison.detected, planted);
  EXPECT_EQ(taker.comparison.ghost_detections, planted);
  EXPECT_EQ(taker.comparison.matched, 0u);  // the ghost lies farther than 2 px from the stripe
  std::ifstream js(dir / "score_taker/score.json");
  EXPECT_EQ(nlohmann::json::parse(js)["scan"]["ghost_detections"], planted);
}

TEST(DatasetJobRefusalTest, NoTruthOrCalibrationIsRefusedByFlag) {
  const SceneConfig c = LoadSceneConfig(kConfig);
  ScanOptions o;
  o.ground_truth = false;
  const fs::path dir = fs::temp_directory_path() / "povscan_dataset_never_written";
  try {
    RunDataset(c, dir, o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.source(), "--no-truth");
  }
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace povscan::pipeline
