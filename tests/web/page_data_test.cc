// What the page reads: embedded assets, packed points, profiles, display images, encodings.

#include "web/page_data.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "web/assets.h"

namespace povscan::web {
namespace {

namespace fs = std::filesystem;

TEST(Assets, ThePageAndThreeJsAreEmbedded) {
  for (const char* name :
       {"viewer.html", "viewer.css", "viewer.js", "three.min.js", "OrbitControls.js"}) {
    const Asset* a = FindAsset(name);
    ASSERT_NE(a, nullptr) << name;
    EXPECT_GT(a->data.size(), 1000u) << name;
  }
  // Debian's libjs-three r111, served from the binary, not a CDN.
  EXPECT_NE(AssetData("three.min.js").find("REVISION=\"111\""), std::string_view::npos);
  EXPECT_NE(AssetData("OrbitControls.js").find("OrbitControls"), std::string_view::npos);
  EXPECT_EQ(AssetData("viewer.html").find("http"), std::string_view::npos) << "no remote URL";
  EXPECT_EQ(FindAsset("../secret"), nullptr);
  EXPECT_THROW(AssetData("nope.js"), Error);
  EXPECT_EQ(ContentTypeFor("a.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(ContentTypeFor("cloud.ply"), "application/octet-stream");
  EXPECT_EQ(ContentTypeFor("coverage.png"), "image/png");
}

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

TEST(ScriptSafe, NothingClosesTheScriptElement) {
  EXPECT_EQ(ScriptSafeJson(R"({"a":"</script><!--"})"), R"({"a":"\u003c/script>\u003c!--"})");
  EXPECT_EQ(ScriptSafeJs("x='</SCRIPT>'; y = a</b;"), "x='<\\/SCRIPT>'; y = a</b;");
  EXPECT_THROW(ScriptSafeJs("var s = '<!--';"), Error);
}

TEST(PointRecords, PackedWithErrorsAndDecimated) {
  cloud::PointCloud cloud(10);
  for (int i = 0; i < 10; ++i) {
    cloud[i].p_W = Eigen::Vector3d(i, 2 * i, 3 * i);
    cloud[i].frame = i / 2;
    cloud[i].camera = i % 2;
  }
  std::vector<PointRecord> r;
  AppendRecords(cloud, {}, 100, &r);
  ASSERT_EQ(r.size(), 10u);
  EXPECT_TRUE(std::isnan(r[3].error_mm));  // no truth
  EXPECT_EQ(r[3].frame, 101u);
  EXPECT_EQ(r[3].camera, 1u);
  EXPECT_FLOAT_EQ(r[3].z, 9.f);
  size_t stride = 0;
  const auto d = DecimatedRecords(cloud, std::vector<float>(10, 0.5f), 4, &stride);
  EXPECT_EQ(stride, 3u);
  ASSERT_EQ(d.size(), 4u);  // points 0, 3, 6, 9
  EXPECT_FLOAT_EQ(d[3].x, 9.f);
  EXPECT_FLOAT_EQ(d[3].error_mm, 0.5f);
}

TEST(Profiles, ExtractedAndTrueRowsNullWhereNone) {
  image_proc::StripeProfile p(3);
  p[1] = {20.5, true, 0.4, 0.4};
  std::vector<std::vector<cloud::TruthCrossing>> truth(3);
  truth[1] = {{20.4, cloud::TruthFlag::kValid, {}, 1}};
  // As the page receives it: NaN is written as null.
  const auto j = nlohmann::json::parse(ProfileOf(p, truth).ToJson().dump());
  EXPECT_TRUE(j["rows"][0].is_null());
  EXPECT_DOUBLE_EQ(j["rows"][1].get<double>(), 20.5);
  EXPECT_TRUE(j["truth_rows"][2].is_null());
  EXPECT_EQ(j["truth_flags"][1], 0);
  EXPECT_EQ(j["truth_flags"][0], -1);
  EXPECT_TRUE(ProfileOf(p, {}).ToJson()["truth_rows"].empty());  // without the truth
}

TEST(DisplayPng, TheRenderedRowsScaledToTheBrightest) {
  const fs::path file =
      fs::temp_directory_path() / ("povscan_display_" + std::to_string(getpid()) + ".png");
  cv::Mat img(40, 30, CV_16UC1, cv::Scalar(0));
  img.row(20).setTo(1000);  // a dim stripe: display scales it to white
  img.at<uint16_t>(21, 5) = 250;
  ASSERT_TRUE(cv::imwrite(file.string(), img));
  const auto png = DisplayPng(file, 10, 29);
  const cv::Mat out = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  fs::remove(file);
  ASSERT_EQ(out.rows, 20);
  ASSERT_EQ(out.cols, 30);
  EXPECT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(out.at<uint8_t>(10, 0), 255);
  EXPECT_EQ(out.at<uint8_t>(11, 5), 128);  // sqrt(0.25) = 0.5
  EXPECT_EQ(out.at<uint8_t>(0, 0), 0);
  EXPECT_THROW(DisplayPng("/nonexistent.png", 0, 1), Error);
}

}  // namespace
}  // namespace povscan::web
