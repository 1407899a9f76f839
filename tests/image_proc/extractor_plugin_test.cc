#include "image_proc/extractor_plugin.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <thread>

#include "core/error.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::image_proc {
namespace {

namespace fs = std::filesystem;

const fs::path kWcog = POVSCAN_WCOG_PLUGIN;
fs::path Bad(const std::string& kind) { return fs::path(POVSCAN_BAD_PLUGIN_DIR) / (kind + ".so"); }

// A 96-column x 200-row image: a Gaussian stripe (sigma 1.3 px) wandering over rows 60-140 on a
// noisy background of 0.03, dark columns 10-14 (no stripe) and a stripe cut by an occlusion edge
// in columns 30-34 (as the truncation check must see it).
cv::Mat TestImage() {
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.03f, 0.004f);
  cv::Mat img(200, 96, CV_32FC1);
  for (int u = 0; u < img.cols; ++u) {
    const double c = 100 + 35 * std::sin(u / 9.0) + 0.37 * u / 96.0;
    for (int v = 0; v < img.rows; ++v) {
      double x = noise(rng);
      if (u < 10 || u > 14) x += 0.8 * std::exp(-(v - c) * (v - c) / (2 * 1.3 * 1.3));
      if (u >= 30 && u <= 34 && v > c) x = 0.03;
      img.at<float>(v, u) = static_cast<float>(x);
    }
  }
  return img;
}

ExtractorParams Plugin(const fs::path& lib) {
  ExtractorParams p;
  p.method = ExtractorMethod::kPlugin;
  p.plugin = lib.string();
  return p;
}

// The example plug-in copies the built-in `cog`: the same columns found, the same rows to 0.001 px
// (the bound), with a fixed and with the automatic background, over the whole image and a
// band of rows.
TEST(ExtractorPluginTest, WcogAgreesWithBuiltInCog) {
  const cv::Mat img = TestImage();
  for (double background : {0.03, -1.0}) {
    for (auto [first, last] : {std::pair{0, -1}, std::pair{50, 150}}) {
      ExtractorParams cog;
      cog.method = ExtractorMethod::kCentreOfGravity;
      cog.background = background;
      ExtractorParams plug = Plugin(kWcog);
      plug.background = background;
      const StripeProfile a = ExtractStripe(img, cog, first, last);
      const StripeProfile b = ExtractStripe(img, plug, first, last, "test image");
      ASSERT_EQ(a.size(), b.size());
      double worst = 0;
      int valid = 0;
      for (size_t u = 0; u < a.size(); ++u) {
        ASSERT_EQ(a[u].valid, b[u].valid) << "column " << u << " background " << background;
        if (!a[u].valid) continue;
        ++valid;
        worst = std::max(worst, std::abs(a[u].v - b[u].v));
        EXPECT_DOUBLE_EQ(a[u].quality, b[u].quality) << "column " << u;
      }
      EXPECT_LT(worst, 0.001) << "background " << background << " band " << first;
      EXPECT_GT(valid, 70);                                          // the stripe is found...
      for (int u = 10; u <= 14; ++u) EXPECT_FALSE(b[u].valid) << u;  // ...but not where dark
      std::cerr << "[ measured ] wcog vs cog, background " << background << ", rows " << first
                << ".." << last << ": " << valid << " columns, max |dv| " << worst << " px\n";
    }
  }
}

// Concurrent callers each get a host of their own and the same answer.
TEST(ExtractorPluginTest, ConcurrentCallsAgree) {
  const cv::Mat img = TestImage();
  const StripeProfile ref = ExtractStripe(img, Plugin(kWcog));
  std::vector<StripeProfile> got(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 20; ++i) got[t] = ExtractStripe(img, Plugin(kWcog));
    });
  for (auto& t : threads) t.join();
  for (const auto& p : got)
    for (size_t u = 0; u < ref.size(); ++u) {
      EXPECT_EQ(p[u].valid, ref[u].valid);
      if (p[u].valid) {
        EXPECT_EQ(p[u].v, ref[u].v);
      }
    }
}

// A host started by a thread that has since ended still serves (hosts once died with the thread
// that spawned them: PR_SET_PDEATHSIG is per thread).
TEST(ExtractorPluginTest, HostsOutliveTheThreadThatStartedThem) {
  const fs::path copy = fs::path(testing::TempDir()) / "wcog_thread_copy.so";
  fs::copy_file(kWcog, copy, fs::copy_options::overwrite_existing);
  const cv::Mat img = TestImage();
  StripeProfile first;
  std::thread([&] { first = ExtractStripe(img, Plugin(copy)); }).join();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const StripeProfile again = ExtractStripe(img, Plugin(copy), 0, -1, "after the thread");
  for (size_t u = 0; u < first.size(); ++u) EXPECT_EQ(again[u].v, first[u].v);
}

// The error of `lib` on one extraction (or its load), which must name the library.
std::string ErrorOf(const fs::path& lib, double timeout_s = 60) {
  ExtractorParams p = Plugin(lib);
  p.plugin_timeout_s = timeout_s;
  try {
    ExtractStripe(TestImage(), p, 40, 160, "images/f000007_c1.png");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("plug-in " + lib.string() + ": "), std::string::npos)
        << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << lib << " was accepted";
  return "";
}

TEST(ExtractorPluginTest, RefusesALibraryThatDoesNotLoad) {
  const fs::path text = fs::path(testing::TempDir()) / "not_a_library.so";
  std::ofstream(text) << "this is a text file, not an ELF shared object\n";
  EXPECT_NE(ErrorOf(text).find("cannot load the library: "), std::string::npos);
  EXPECT_NE(ErrorOf(fs::path(testing::TempDir()) / "absent.so").find("cannot load the library"),
            std::string::npos);
}

TEST(ExtractorPluginTest, RefusesAWrongAbiVersion) {
  EXPECT_NE(ErrorOf(Bad("bad_wrong_abi"))
                .find("built for extractor ABI version 999, but povscan supports version 1"),
            std::string::npos);
}

TEST(ExtractorPluginTest, RefusesAMissingEntry) {
  EXPECT_NE(ErrorOf(Bad("bad_no_entry")).find("exports no povscan_extractor_entry"),
            std::string::npos);
}

TEST(ExtractorPluginTest, RefusesANonFiniteRowNamingTheImage) {
  const std::string e = ErrorOf(Bad("bad_nan"));
  EXPECT_NE(e.find("returned row nan at column 3 (not finite) on image images/f000007_c1.png"),
            std::string::npos)
      << e;
}

TEST(ExtractorPluginTest, RefusesARowOutsideTheBand) {
  const std::string e = ErrorOf(Bad("bad_out_of_range"));
  EXPECT_NE(e.find("returned row 210 at column 5, outside the band of rows [40, 160]"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("on image images/f000007_c1.png"), std::string::npos) << e;
}

// A crash is reported (and again on the next call, from a fresh host), never fatal to povscan.
TEST(ExtractorPluginTest, ReportsACrashNamingTheImage) {
  for (int i = 0; i < 2; ++i) {
    const std::string e = ErrorOf(Bad("bad_crash"));
    EXPECT_NE(e.find("crashed (signal 11, Segmentation fault) on image images/f000007_c1.png"),
              std::string::npos)
        << e;
  }
}

TEST(ExtractorPluginTest, KillsAHungPlugin) {
  const std::string e = ErrorOf(Bad("bad_hang"), 0.5);
  EXPECT_NE(e.find("did not answer within 0.5 s on image images/f000007_c1.png; killed"),
            std::string::npos)
      << e;
}

TEST(ExtractorPluginTest, PassesOnThePluginsOwnFailure) {
  const std::string e = ErrorOf(Bad("bad_fail"));
  EXPECT_NE(e.find("failed (extract returned 7): no stripe model for a band of 121 rows"),
            std::string::npos)
      << e;
}

TEST(ExtractorPluginTest, ParsesChoicesAndNames) {
  const ExtractorChoice c = ParseExtractor("plugin:" + kWcog.string(), "--extractor");
  EXPECT_EQ(c.method, ExtractorMethod::kPlugin);
  EXPECT_EQ(c.plugin, kWcog.string());
  EXPECT_EQ(ExtractorName(c), "plugin:wcog");
  EXPECT_EQ(ExtractorName(ExtractorMethod::kPlugin, "/x/libmy.fit.so"), "plugin:my");
  EXPECT_EQ(ExtractorName(ParseExtractor("steger", "--extractor")), "steger");
  EXPECT_THROW(ParseExtractor("plugin", "--extractor"), Error);
  EXPECT_THROW(ParseExtractor("plugin:", "--extractor"), Error);
  try {
    ParseExtractor("plugin:nope.so", "--extractor", "/tmp/base");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "--extractor: plug-in /tmp/base/nope.so: no such file");
  }
}

TEST(ExtractorPluginTest, LoadsThePluginKeyRelativeToTheFile) {
  const fs::path dir = kWcog.parent_path();
  const fs::path yaml = dir / "extractor_test.yaml";
  std::ofstream(yaml) << "extractor: { plugin: " << kWcog.filename().string()
                      << ", window_px: 6, plugin_timeout_s: 5 }\n";
  const ExtractorParams p = LoadExtractorParams(LoadYamlFile(yaml).Child("extractor"));
  EXPECT_EQ(p.method, ExtractorMethod::kPlugin);
  EXPECT_EQ(p.plugin, kWcog.string());
  EXPECT_EQ(p.window_px, 6);
  EXPECT_EQ(p.plugin_timeout_s, 5);
  std::ofstream(yaml) << "extractor: { method: cog, plugin: wcog.so }\n";
  EXPECT_THROW(LoadExtractorParams(LoadYamlFile(yaml).Child("extractor")), Error);
  std::ofstream(yaml) << "extractor: { method: plugin }\n";
  EXPECT_THROW(LoadExtractorParams(LoadYamlFile(yaml).Child("extractor")), Error);
  // A time-out that is negative, huge or no number is refused naming the key.
  for (const char* bad : {"-1", "1e308", "nan", "soon"}) {
    std::ofstream(yaml) << "extractor: { plugin: " << kWcog.filename().string()
                        << ", plugin_timeout_s: " << bad << " }\n";
    try {
      LoadExtractorParams(LoadYamlFile(yaml).Child("extractor"));
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("plugin_timeout_s")) << bad;
    }
  }
  fs::remove(yaml);
}

}  // namespace
}  // namespace povscan::image_proc
