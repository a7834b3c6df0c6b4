// The preoperative pipeline (tools/canal) against simulated micro-CT scans
// of known canals (sim/micro_ct.h): the truth is the geometry the phantom
// was scanned from, not anything the pipeline computes. Bounds: the canal
// length within 1 %, the centre line within 2 voxels of the true path, the
// volume within 3 %.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>
#include <string>

#include "canal_pipeline.h"
#include "dentibot/sim/canal_model.h"
#include "dentibot/sim/micro_ct.h"
#include "phantom.h"

namespace {

using namespace dentibot;
using canal::CanalError;

constexpr double kVoxel = 20e-6;

std::string tempDir(const char* name) {
  char tmpl[256];
  std::snprintf(tmpl, sizeof tmpl, "/tmp/dentibot-canal-%s-XXXXXX", name);
  const char* d = ::mkdtemp(tmpl);
  EXPECT_NE(d, nullptr);
  return d != nullptr ? std::string(d) : std::string("/tmp");
}

void removeTree(const std::string& dir) {
  const std::string cmd = "rm -rf '" + dir + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
}

// A short curved canal (4 mm, bending in x and y) in a small tooth: quick to scan.
sim::ToothPhantom shortTooth() {
  sim::ToothPhantom t;
  const bool parsed = control::parseCanalModel("T1 4.0 0.38 0.12 0 0 0 0.004 0.02 0 0 0 0 0 0 0.008 0 0", t.canal);
  EXPECT_TRUE(parsed);
  t.crown_height = 0.8e-3;
  t.access_radius = 0.6e-3;
  t.dentin_margin = 0.4e-3;
  t.top_radius = 1.0e-3;
  t.root_beyond_apex = 0.3e-3;
  t.void_offset = 0.15e-3;
  return t;
}

canal::ReadOptions pngSpacing() {
  canal::ReadOptions o;
  o.spacing_mm = {kVoxel * 1e3, kVoxel * 1e3, kVoxel * 1e3};
  return o;
}

// Largest distance (m) from the extracted path to the true one, both in the
// scan's frame, over the extracted path from the entrance to the apex.
// A slice stack's frame has its origin at the first voxel's centre; a DICOM
// series carries the scan's own positions.
double maxPathDeviation(const canal::CanalExtraction& e, const sim::ToothPhantom& t, const sim::ScanGeometry& g) {
  const double apex = t.canal.apexDepth();
  const control::Vec3 origin = e.input.format == "DICOM" ? control::Vec3::Zero() : g.voxelCentre(0, 0, 0);
  std::vector<control::Vec3> truth;
  for (int i = 0; i <= 4000; ++i) truth.push_back(g.pathInScan(t.canal, apex * i / 4000.0) - origin);
  double worst = 0.0;
  for (int i = 0; i <= 200; ++i) {
    const auto p = canal::pathPointInScan(e, e.apex_depth_mm * i / 200.0);
    const control::Vec3 q(p[0] * 1e-3, p[1] * 1e-3, p[2] * 1e-3);
    double best = 1.0;
    for (const auto& c : truth) best = std::min(best, (q - c).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

struct Scanned {
  std::string dir;
  sim::ToothPhantom tooth;
  sim::ScannerConfig scanner;
  sim::ScanGeometry geometry;
};

Scanned scanPng(const char* name, const sim::ToothPhantom& tooth, double tilt_deg = 0.0) {
  Scanned s;
  s.dir = tempDir(name) + "/png";
  s.tooth = tooth;
  s.scanner.voxel = kVoxel;
  s.scanner.tilt = tilt_deg * 3.14159265358979323846 / 180.0;
  s.geometry = sim::scanGeometry(tooth, s.scanner);
  std::string err;
  EXPECT_TRUE(sim::writePngStack(tooth, s.scanner, s.dir, err)) << err;
  return s;
}

class CanalPipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { base_ = new Scanned(scanPng("base", shortTooth())); }
  static void TearDownTestSuite() {
    removeTree(base_->dir.substr(0, base_->dir.rfind('/')));
    delete base_;
  }
  static Scanned* base_;
};
Scanned* CanalPipeline::base_ = nullptr;

TEST_F(CanalPipeline, RecoversTheLengthCentreLineAndVolumeOfAKnownCanal) {
  const canal::CanalExtraction e = canal::extractCanal(canal::readScan(base_->dir, pngSpacing()), {});
  const double L = base_->tooth.canal.length_mm;
  EXPECT_NEAR(e.length_mm, L, 0.01 * L);
  EXPECT_LT(maxPathDeviation(e, base_->tooth, base_->geometry), 2.0 * kVoxel);
  const double V = sim::trueCanalVolume(base_->tooth) * 1e9;
  EXPECT_NEAR(e.volume_mm3, V, 0.03 * V);
  EXPECT_NEAR(e.model.entrance_radius_mm, 0.38, 0.02);
  EXPECT_NEAR(e.model.apex_radius_mm, 0.12, 0.02);
  // The model file loads as the controller loads it, with the same length.
  control::CanalModel loaded;
  const std::string text = canal::modelFileText(e, "test");
  const std::string line = text.substr(text.rfind('\n', text.size() - 2) + 1);
  ASSERT_TRUE(control::parseCanalModel(line.c_str(), loaded)) << line;
  EXPECT_NEAR(loaded.length_mm, e.length_mm, 1e-5);
  // The entrance is where the phantom put it.
  EXPECT_NEAR(e.origin_P_scan_mm[2], (base_->geometry.entrance_V.z() - base_->geometry.voxelCentre(0, 0, 0).z()) * 1e3,
              1.0 * kVoxel * 1e3);
}

TEST_F(CanalPipeline, TheUnrelatedVoidIsReportedAndNotTakenForTheCanal) {
  const canal::CanalExtraction e = canal::extractCanal(canal::readScan(base_->dir, pngSpacing()), {});
  ASSERT_EQ(e.voids.size(), 1u);
  const double r = base_->tooth.void_radius * 1e3;
  EXPECT_NEAR(e.voids[0].volume_mm3, 4.0 / 3.0 * 3.14159265358979323846 * r * r * r, 0.3 * 4.0 / 3.0 * 3.14159 * r * r * r);
}

TEST_F(CanalPipeline, AFitBeyondItsResidualBoundIsRefused) {
  canal::ExtractOptions o;
  o.max_residual_um = 0.1;
  EXPECT_THROW(canal::extractCanal(canal::readScan(base_->dir, pngSpacing()), o), CanalError);
}

TEST_F(CanalPipeline, BadInputIsNamed) {
  const auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const CanalError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message([] { canal::readScan("/nonexistent/scan", {}); }).find("/nonexistent/scan"), std::string::npos);
  EXPECT_NE(message([&] { canal::readScan(base_->dir, {}); }).find("--spacing"), std::string::npos);
  // A stack cut before the apex: the canal leaves the volume.
  const std::string cut = tempDir("cut");
  ASSERT_EQ(std::system(("cp " + base_->dir + "/slice_*.png " + cut).c_str()), 0);
  const int n = base_->geometry.nz;
  for (int k = n - 60; k < n; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "/slice_%04d.png", k);
    ASSERT_EQ(::unlink((cut + name).c_str()), 0);
  }
  const std::string cut_message = message([&] { canal::extractCanal(canal::readScan(cut, pngSpacing()), {}); });
  EXPECT_NE(cut_message.find("leaves the volume"), std::string::npos) << cut_message;
  // A slice of another size.
  std::string err;
  ASSERT_TRUE(sim::writePng16(cut + "/slice_9999.png", 10, 10, std::vector<std::uint16_t>(100, 1000), err)) << err;
  EXPECT_NE(message([&] { canal::readScan(cut, pngSpacing()); }).find("slice_9999.png: 10 x 10 pixels"), std::string::npos);
  removeTree(cut);
}

TEST(CanalPipelineScans, ACanalClosedToTheTopIsNoCanal) {
  sim::ToothPhantom t = shortTooth();
  t.access_radius = 0.0;  // no access cavity: the canal is a closed hollow
  t.crown_height = 0.5e-3;
  const Scanned s = scanPng("closed", t);
  try {
    canal::extractCanal(canal::readScan(s.dir, pngSpacing()), {});
    ADD_FAILURE() << "a closed canal was taken for the canal";
  } catch (const CanalError& e) {
    EXPECT_NE(std::string(e.what()).find("no canal found"), std::string::npos) << e.what();
  }
  removeTree(s.dir.substr(0, s.dir.rfind('/')));
}

TEST(CanalPipelineScans, ATiltedScanIsOrientedAlongTheCanal) {
  const Scanned s = scanPng("tilted", shortTooth(), 8.0);
  const canal::CanalExtraction e = canal::extractCanal(canal::readScan(s.dir, pngSpacing()), {});
  EXPECT_TRUE(e.resampled);
  EXPECT_GT(e.tilt_deg, 5.0);
  const double L = s.tooth.canal.length_mm;
  EXPECT_NEAR(e.length_mm, L, 0.01 * L);
  EXPECT_LT(maxPathDeviation(e, s.tooth, s.geometry), 2.0 * kVoxel);
  removeTree(s.dir.substr(0, s.dir.rfind('/')));
}

TEST(CanalPipelineScans, ShapingMeasuredFromTwoScansGivesTheTrueEnlargement) {
  sim::ToothPhantom before = shortTooth(), after = shortTooth();
  // A canal widened over its upper two thirds, as a file shapes it.
  for (int i = 0; i <= 64; ++i) {
    const double z = before.canal.apexDepth() * i / 64.0;
    const double r = before.radiusAtDepth(z);
    after.radius_samples.push_back(i < 43 ? std::max(r, 0.30e-3 + (0.42e-3 - 0.30e-3) * (1.0 - i / 43.0)) : r);
  }
  const Scanned b = scanPng("before", before), a = scanPng("after", after);
  const canal::CanalExtraction eb = canal::extractCanal(canal::readScan(b.dir, pngSpacing()), {});
  const canal::CanalExtraction ea = canal::extractCanal(canal::readScan(a.dir, pngSpacing()), {});
  const double truth = sim::trueCanalVolume(after) / sim::trueCanalVolume(before);
  EXPECT_GT(truth, 1.1);
  EXPECT_NEAR(eb.volume_mm3, sim::trueCanalVolume(before) * 1e9, 0.03 * sim::trueCanalVolume(before) * 1e9);
  EXPECT_NEAR(ea.volume_mm3, sim::trueCanalVolume(after) * 1e9, 0.03 * sim::trueCanalVolume(after) * 1e9);
  EXPECT_NEAR(ea.volume_mm3 / eb.volume_mm3, truth, 0.02 * truth);
  EXPECT_NEAR(ea.length_mm, eb.length_mm, 0.02);
  removeTree(b.dir.substr(0, b.dir.rfind('/')));
  removeTree(a.dir.substr(0, a.dir.rfind('/')));
}

// The done-when case: the acrylic model A1 at 20 um, as DICOM.
TEST(CanalPipelineScans, TheA1PhantomAsDicomWithinOnePercentAndTwoVoxels) {
  sim::ToothPhantom t;
  t.canal = *sim::findCanalModel("A1");
  sim::ScannerConfig scanner;
  scanner.voxel = kVoxel;
  const std::string dir = tempDir("a1");
  const canal::PhantomFiles files = canal::writePhantom(t, scanner, dir + "/scan", canal::PhantomFormats{true, false, false}, {});
  const canal::ScanInput in = canal::readScan(dir + "/scan", {});
  EXPECT_EQ(in.format, "DICOM");
  EXPECT_NEAR(in.spacing_mm[2], kVoxel * 1e3, 1e-6);
  const canal::CanalExtraction e = canal::extractCanal(in, {});
  EXPECT_NEAR(e.length_mm, t.canal.length_mm, 0.01 * t.canal.length_mm);
  EXPECT_LT(maxPathDeviation(e, t, files.geometry), 2.0 * kVoxel);
  // The radius profile: the flare's exponent and the two radii.
  std::printf("A1 from DICOM: entrance %.4f mm, apex %.4f mm, p %.3f, rms %.1f um\n", e.model.entrance_radius_mm,
              e.model.apex_radius_mm, e.model.radius_exponent, e.radius_fit_rms_um);
  EXPECT_NEAR(e.model.radius_exponent, t.canal.radius_exponent, 0.1);
  EXPECT_NEAR(e.model.entrance_radius_mm, t.canal.entrance_radius_mm, 0.02);
  EXPECT_NEAR(e.model.apex_radius_mm, t.canal.apex_radius_mm, 0.02);
  EXPECT_LT(e.radius_fit_rms_um, kVoxel * 1e6);
  // A missing slice in the series: its spacing is no longer uniform.
  ASSERT_EQ(::unlink((dir + "/scan/slice_0300.dcm").c_str()), 0);
  try {
    canal::readScan(dir + "/scan", {});
    ADD_FAILURE() << "a series with a missing slice was read";
  } catch (const CanalError& err) {
    EXPECT_NE(std::string(err.what()).find("inconsistent slice spacing"), std::string::npos) << err.what();
  }
  removeTree(dir);
}

}  // namespace
