// dentibot-canal: the preoperative step of SPEC 9 (docs/canal-pipeline.md).
//   dentibot-canal phantom --out DIR [--model A1 | --canal-file F] [--voxel-um U] [--noise S] [--tilt-deg T]
//                          [--seed N] [--no-void] [--format dicom,png,tiff]
//       a simulated micro-CT of a tooth with a known canal: DIR/slice_NNNN.dcm (DICOM),
//       DIR/png/slice_NNNN.png and DIR/tiff/slice_NNNN.tif (16-bit), DIR/scan.txt (the truth)
//   dentibot-canal extract DIR --out MODEL [--spacing SX SY SZ] [--flip] [--threshold V]
//                          [--axis X Y Z | --volume-axis] [--entrance-mm D] [--max-residual-um U]
//                          [--name NAME] [--mesh FILE]... [--report FILE] [--overlay PNG] [--render PNG]
//                          [--truth SCAN_TXT]
//       a DICOM series or a PNG/TIFF slice stack (then --spacing, mm) to the canal model
//       `dentibot sim --canal-file` and the controller's [canal] file load
//   dentibot-canal compare BEFORE AFTER [--spacing SX SY SZ] [--out FILE]
//       volume and length of the canal in two scans and the enlargement ratio
// Exit status: 0; 2 bad usage or bad input (named: a missing or unreadable series, inconsistent
// spacing, no canal, a path that leaves the volume, a fit beyond its bound); 3 an output could
// not be written (existing files are never written over).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <unistd.h>
#include <string>
#include <vector>

#include "canal_pipeline.h"
#include "dentibot/cli/options.h"
#include "dentibot/firmware/canal_file.h"
#include "dentibot/sim/canal_model.h"
#include "phantom.h"
#include "report_output.h"

namespace {

using namespace dentibot;
using namespace dentibot::canal;

constexpr int kExitInput = 2;
constexpr int kExitOutput = 3;

std::string commandLine(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    if (i > 0) s += " ";
    s += argv[i];
  }
  return s;
}

struct ReadArgs {
  std::vector<double> spacing;
  bool flip = false;
  double threshold = std::nan("");
  ReadOptions options() const {
    ReadOptions o;
    if (spacing.size() == 3) o.spacing_mm = {spacing[0], spacing[1], spacing[2]};
    o.flip = flip;
    return o;
  }
};

void addReadOptions(CLI::App* c, ReadArgs& a) {
  c->add_option("--spacing", a.spacing, "voxel size SX SY SZ in mm (a slice stack needs it; overrides a DICOM series')")
      ->expected(3)
      ->check(cli::Number(1e-4, 1.0));
  c->add_flag("--flip", a.flip, "the access opening is towards the last slice");
  c->add_option("--threshold", a.threshold, "dentin above this value (default: Otsu's level)")->check(cli::Number(-1e9, 1e9));
}

int fail(const std::exception& e, int status) {
  std::fprintf(stderr, "dentibot-canal: %s\n", e.what());
  return status;
}

void printSummary(const CanalExtraction& e) {
  std::printf("canal %s: length %.3f mm, volume %.4f mm^3, entrance radius %.4f mm, apex radius %.4f mm, radius exponent %.3f\n",
              e.model.name, e.length_mm, e.volume_mm3, e.model.entrance_radius_mm, e.model.apex_radius_mm,
              e.model.radius_exponent);
  std::printf("  axis %.2f deg from the slice normal%s; path fit residual rms %.1f um, max %.1f um; %zu other void(s)\n",
              e.tilt_deg, e.resampled ? " (resampled)" : "", e.fit_rms_um, e.fit_max_um, e.voids.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dentibot-canal: micro-CT of a tooth -> the canal model (SPEC 9); a phantom generator; before/after comparison"};
  app.require_subcommand(1);
  const std::string command = commandLine(argc, argv);

  // phantom
  std::string ph_out, ph_model = "A1", ph_canal_file, ph_format = "dicom,png";
  double ph_voxel_um = 20.0, ph_noise = 800.0, ph_tilt_deg = 0.0;
  std::uint32_t ph_seed = 1;
  bool ph_no_void = false;
  CLI::App* phantom = app.add_subcommand("phantom", "a simulated micro-CT of a tooth with a known canal (sim/micro_ct.h)");
  phantom->add_option("--out", ph_out, "the scan's folder (created; nothing in it is written over)")->required();
  auto* model_opt = phantom->add_option("--model", ph_model, "the canal: a built-in model (A1-A5, B1-B5, L1; docs/canal-models.md)");
  phantom->add_option("--canal-file", ph_canal_file, "the canal: the first model of this file")->excludes(model_opt);
  phantom->add_option("--voxel-um", ph_voxel_um, "voxel size, um")->check(cli::Number(10.0, 50.0));
  phantom->add_option("--noise", ph_noise, "Gaussian noise, in value units (dentin 20000, air 1000)")->check(cli::Number(0.0, 5000.0));
  phantom->add_option("--tilt-deg", ph_tilt_deg, "the tooth's axis leans this far from the slice normal")->check(cli::Number(0.0, 20.0));
  cli::addSeed(*phantom, ph_seed);
  phantom->add_flag("--no-void", ph_no_void, "without the unrelated void in the dentin");
  phantom->add_option("--format", ph_format, "a comma list of dicom (DIR), png (DIR/png), tiff (DIR/tiff)")->check([](const std::string& v) {
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = v.find(',', start);
      const std::string f = v.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (f != "dicom" && f != "png" && f != "tiff") return std::string("\"") + f + "\" is not dicom, png or tiff";
      if (comma == std::string::npos) return std::string();
      start = comma + 1;
    }
  });

  // extract
  std::string ex_dir, ex_out, ex_report, ex_overlay, ex_render, ex_name = "CT1";
  std::vector<std::string> ex_mesh;
  std::vector<double> ex_axis;
  bool ex_volume_axis = false;
  double ex_entrance = std::nan(""), ex_max_residual = 0.0;
  ReadArgs ex_read;
  CLI::App* extract = app.add_subcommand("extract", "a micro-CT volume to the canal model (and its surface, report, pictures)");
  extract->add_option("DIR", ex_dir, "a DICOM series' folder or a folder of PNG/TIFF slices (file-name order)")->required();
  extract->add_option("--out", ex_out, "the canal model file (control/canal_path.h format)")->required();
  addReadOptions(extract, ex_read);
  auto* axis_opt = extract->add_option("--axis", ex_axis, "the tooth's long axis X Y Z in the scan's frame (default: the canal's principal axis)")
                       ->expected(3)
                       ->check(cli::Number(-1.0, 1.0));
  extract->add_flag("--volume-axis", ex_volume_axis, "use the slices as scanned (the axis is their normal)")->excludes(axis_opt);
  extract->add_option("--entrance-mm", ex_entrance, "the canal entrance this far below the tooth's top face (default: the access cavity's floor)")
      ->check(cli::Number(0.0, 30.0));
  extract->add_option("--max-residual-um", ex_max_residual, "bound of the path fit's largest residual (default 3 voxels)")
      ->check(cli::Number(0.1, 1000.0));
  extract->add_option("--name", ex_name, "the model's name (at most 15 characters)")->check([](const std::string& s) {
    return (s.empty() || s.size() > 15 || s.find_first_of(" \t#") != std::string::npos) ? std::string("1-15 characters, no blanks or '#'")
                                                                                         : std::string();
  });
  extract->add_option("--mesh", ex_mesh, "the canal's surface in {P}, mm: FILE.stl, FILE.vtp or FILE.vtk (repeatable)");
  extract->add_option("--report", ex_report, "a Markdown report: every step's figures and the radius profile");
  extract->add_option("--overlay", ex_overlay, "PNG: the section along the canal and a slice, with the threshold, Canny's edges and the path");
  std::string ex_truth;
  extract->add_option("--truth", ex_truth, "a phantom's scan.txt: print the length, volume and centre-line errors against it");
  extract->add_option("--render", ex_render, "PNG: the canal's surface with its centre line (VTK, needs an X display: xvfb-run)");

  // compare
  std::string cmp_before, cmp_after, cmp_out;
  ReadArgs cmp_read;
  CLI::App* compare = app.add_subcommand("compare", "volume and length before and after shaping, and the enlargement ratio");
  compare->add_option("BEFORE", cmp_before, "the scan before shaping")->required();
  compare->add_option("AFTER", cmp_after, "the scan after shaping")->required();
  addReadOptions(compare, cmp_read);
  compare->add_option("--out", cmp_out, "also write the table to this Markdown file");

  return cli::runProgram(app, argc, argv, [&]() -> int {
    try {
      if (phantom->parsed()) {
        sim::ToothPhantom tooth;
        if (!ph_canal_file.empty()) {
          char why[256];
          if (!firmware::loadCanalFile(ph_canal_file.c_str(), tooth.canal, why, sizeof why)) {
            std::fprintf(stderr, "dentibot-canal: --canal-file: %s\n", why);
            return kExitInput;
          }
        } else {
          const control::CanalModel* m = sim::findCanalModel(ph_model.c_str());
          if (m == nullptr) {
            std::fprintf(stderr, "dentibot-canal: --model %s: no such canal model (A1-A5, B1-B5, L1)\n", ph_model.c_str());
            return kExitInput;
          }
          tooth.canal = *m;
        }
        if (ph_no_void) tooth.void_radius = 0.0;
        tooth.fitAccessCavity();
        sim::ScannerConfig scanner;
        scanner.voxel = ph_voxel_um * 1e-6;
        scanner.noise_sigma = ph_noise;
        scanner.tilt = ph_tilt_deg * 3.14159265358979323846 / 180.0;
        scanner.seed = ph_seed;
        PhantomFormats formats;
        formats.dicom = ph_format.find("dicom") != std::string::npos;
        formats.png = ph_format.find("png") != std::string::npos;
        formats.tiff = ph_format.find("tiff") != std::string::npos;
        const sim::ScanGeometry g = sim::scanGeometry(tooth, scanner);
        std::fprintf(stderr, "phantom %s: %d x %d x %d voxels of %.1f um\n", tooth.canal.name, g.nx, g.ny, g.nz, ph_voxel_um);
        int shown = 0;
        writePhantom(tooth, scanner, ph_out, formats, [&](int done, int total) {
          const int tenth = done * 10 / total;
          if (tenth > shown) {
            shown = tenth;
            std::fprintf(stderr, "  slice %d of %d\n", done, total);
          }
        });
        std::printf("phantom %s in %s: canal length %.3f mm, volume %.4f mm^3 (truth in %s/scan.txt)\n", tooth.canal.name,
                    ph_out.c_str(), tooth.canal.length_mm, sim::trueCanalVolume(tooth) * 1e9, ph_out.c_str());
        for (const char* f : {"png", "tiff"}) {
          if ((f[0] == 'p' && formats.png) || (f[0] == 't' && formats.tiff)) {
            std::printf("  %s stack: %s/%s (--spacing %.4f %.4f %.4f)\n", f, ph_out.c_str(), f, ph_voxel_um * 1e-3, ph_voxel_um * 1e-3,
                        ph_voxel_um * 1e-3);
          }
        }
        return 0;
      }
      if (extract->parsed()) {
        ExtractOptions o;
        o.threshold = ex_read.threshold;
        if (ex_axis.size() == 3) {
          o.axis = {ex_axis[0], ex_axis[1], ex_axis[2]};
          if (std::hypot(ex_axis[0], ex_axis[1], ex_axis[2]) < 1e-6) {
            std::fprintf(stderr, "dentibot-canal: --axis: a direction, not zero\n");
            return kExitInput;
          }
        }
        o.use_volume_axis = ex_volume_axis;
        o.entrance_depth_mm = ex_entrance;
        o.max_residual_um = ex_max_residual;
        o.name = ex_name;
        // Refuse existing outputs before the work.
        for (const std::string& p : std::vector<std::string>{ex_out, ex_report, ex_overlay, ex_render}) {
          if (!p.empty() && ::access(p.c_str(), F_OK) == 0) {
            std::fprintf(stderr, "dentibot-canal: %s: exists; an output is never written over\n", p.c_str());
            return kExitOutput;
          }
        }
        std::fprintf(stderr, "reading %s\n", ex_dir.c_str());
        const ScanInput scan = readScan(ex_dir, ex_read.options());
        std::fprintf(stderr, "  %s, %d files, voxel %.4f x %.4f x %.4f mm; extracting\n", scan.format.c_str(), scan.files,
                     scan.spacing_mm[0], scan.spacing_mm[1], scan.spacing_mm[2]);
        const CanalExtraction e = extractCanal(scan, o);
        printSummary(e);
        if (!ex_truth.empty()) {
          const TruthComparison t = compareWithTruth(e, ex_truth);
          std::printf("  against the truth: length %.3f mm (%+.2f %%), volume %.4f mm^3 (%+.2f %%), centre line within %.1f um (%.2f voxels)\n",
                      t.true_length_mm, 100.0 * (e.length_mm / t.true_length_mm - 1.0), t.true_volume_mm3,
                      100.0 * (e.volume_mm3 / t.true_volume_mm3 - 1.0), t.max_centre_deviation_um,
                      t.max_centre_deviation_um / t.voxel_um);
        }
        std::string why;
        if (!tools::writeNewTextFile(ex_out, modelFileText(e, command), why)) throw OutputError(why);
        std::printf("  model: %s\n", ex_out.c_str());
        if (!ex_report.empty()) {
          if (!tools::writeNewTextFile(ex_report, reportText(e, command), why)) throw OutputError(why);
          std::printf("  report: %s\n", ex_report.c_str());
        }
        for (const std::string& m : ex_mesh) {
          writeMesh(e, m);
          std::printf("  mesh: %s\n", m.c_str());
        }
        if (!ex_overlay.empty()) {
          writeOverlayPng(e, ex_overlay);
          std::printf("  overlay: %s\n", ex_overlay.c_str());
        }
        if (!ex_render.empty()) {
          renderSurfacePng(e, ex_render, 600, 1000);
          std::printf("  render: %s\n", ex_render.c_str());
        }
        return 0;
      }
      if (compare->parsed()) {
        ExtractOptions o;
        o.threshold = cmp_read.threshold;
        if (!cmp_out.empty() && ::access(cmp_out.c_str(), F_OK) == 0) {
          std::fprintf(stderr, "dentibot-canal: %s: exists; an output is never written over\n", cmp_out.c_str());
          return kExitOutput;
        }
        std::fprintf(stderr, "reading %s\n", cmp_before.c_str());
        const CanalExtraction b = extractCanal(readScan(cmp_before, cmp_read.options()), o);
        std::fprintf(stderr, "reading %s\n", cmp_after.c_str());
        const CanalExtraction a = extractCanal(readScan(cmp_after, cmp_read.options()), o);
        char buf[2048];
        std::snprintf(buf, sizeof buf,
                      "| scan | canal length [mm] | canal volume [mm^3] | entrance radius [mm] | apex radius [mm] |\n"
                      "|---|---:|---:|---:|---:|\n"
                      "| before (%s) | %.3f | %.4f | %.4f | %.4f |\n"
                      "| after (%s) | %.3f | %.4f | %.4f | %.4f |\n"
                      "\nenlargement ratio (volume after / before): %.4f; length after - before: %+.3f mm\n",
                      cmp_before.c_str(), b.length_mm, b.volume_mm3, b.model.entrance_radius_mm, b.model.apex_radius_mm,
                      cmp_after.c_str(), a.length_mm, a.volume_mm3, a.model.entrance_radius_mm, a.model.apex_radius_mm,
                      a.volume_mm3 / b.volume_mm3, a.length_mm - b.length_mm);
        std::fputs(buf, stdout);
        if (!cmp_out.empty()) {
          std::string why;
          if (!tools::writeNewTextFile(cmp_out, "# Canal before and after shaping\n\n`" + command + "`\n\n" + buf, why)) throw OutputError(why);
        }
        return 0;
      }
    } catch (const OutputError& e) {
      return fail(e, kExitOutput);
    } catch (const CanalError& e) {
      return fail(e, kExitInput);
    }
    return kExitInput;
  });
}
