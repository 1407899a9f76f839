// report.html: the figures as tables, the files inlined, and nothing that a browser would read
// as the end of a script.

#include "report/html_report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "cloud/ply_io.h"
#include "cloud/scan_files.h"

namespace povscan::report {
namespace {

namespace fs = std::filesystem;

size_t Count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(FiguresHtml, ObjectsAndArraysBecomeTables) {
  const auto j = nlohmann::ordered_json::parse(R"({
    "points": 1234, "extractor": "gaussian", "rms": 0.00012345678, "ok": true,
    "ground_truth": {"rms_mm": 0.001, "flags": {"valid": 3}},
    "passes": [{"name": "a", "frames": 2}, {"name": "b", "extra": "<x>"}],
    "notes": ["left out"]})");
  const std::string h = FiguresHtml(j);
  EXPECT_NE(h.find("<th>points</th><td class=\"num\">1234</td>"), std::string::npos) << h;
  EXPECT_NE(h.find("<td class=\"num\">0.000123457</td>"), std::string::npos);
  EXPECT_NE(h.find("<th>flags.valid</th>"), std::string::npos);
  EXPECT_NE(h.find("<th>extra</th>"), std::string::npos);
  EXPECT_NE(h.find("&lt;x&gt;"), std::string::npos);
  EXPECT_EQ(h.find("left out"), std::string::npos);
  EXPECT_EQ(HtmlEscape("a<b & \"c\"'"), "a&lt;b &amp; &quot;c&quot;&#39;");
}

TEST(WriteHtmlReport, OneSelfContainedFile) {
  const fs::path dir = fs::temp_directory_path() / ("povscan_report_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "report.json") << R"({"points": 3, "notes": ["beware </script> <!-- here"]})";
  std::ofstream(dir / "table.csv") << "name,value\nx,1.5\n";
  cv::imwrite((dir / "plot.png").string(), cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 255)));
  cloud::PointCloud cloud(3);
  for (int i = 0; i < 3; ++i) cloud[i].p_W = Eigen::Vector3d(i, 0, 1);
  cloud::WritePly(cloud, dir / "cloud.ply");
  cloud::WritePointErrors({0.1, 0.2, 0.3}, dir / "point_errors.f32");
  ReportInput in;
  in.dir = dir;
  in.title = "a <test> report";
  in.figures = "report.json";
  in.tables = {"table.csv"};
  in.plots = {"plot.png", "missing.png"};
  in.cloud = "cloud.ply";
  in.point_errors = "point_errors.f32";
  in.links = {{"part", "part/report.html"}};
  const fs::path out = WriteHtmlReport(in);
  std::ifstream f(out);
  std::stringstream s;
  s << f.rdbuf();
  const std::string html = s.str();
  fs::remove_all(dir);
  EXPECT_NE(html.find("<title>a &lt;test&gt; report</title>"), std::string::npos);
  EXPECT_NE(html.find("beware &lt;/script&gt; &lt;!-- here"), std::string::npos);  // the note
  EXPECT_NE(html.find("<td class=\"num\">1.5</td>"), std::string::npos);
  EXPECT_EQ(Count(html, "data:image/png;base64,"), 1u);  // the missing plot is skipped
  EXPECT_NE(html.find("3 of 3 points"), std::string::npos);
  EXPECT_NE(html.find("href=\"part/report.html\""), std::string::npos);
  // Everything inlined: no script or stylesheet is fetched, and every <script> closes once.
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(Count(html, "<script"), 5u);  // three.js, OrbitControls, viewer, the data, the start
  EXPECT_EQ(Count(html, "</script>"), 5u);
}

}  // namespace
}  // namespace povscan::report
