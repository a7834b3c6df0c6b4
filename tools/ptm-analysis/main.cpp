// dentibot-ptm-analysis: the PTM design analyses of SPEC 5.1, each writing
// CSV, PNG plots (gnuplot) and a Markdown summary into --out DIR.
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "dentibot/control/ptm_workspace.h"
#include "ptm_analysis.h"
#include "dentibot/cli/options.h"
#include "report_output.h"

using namespace dentibot::ptm_analysis;
using dentibot::control::ptmNominalPose;
using dentibot::control::radToDeg;

namespace {

const char* kCommands = R"(Commands:
  sensitivity   Monte Carlo error sensitivity: N solves per noise level e = 0..0.5 mm
                (step 0.05), uniform noise per string, initial guess 20 mm away, for
                the 1-1-1-1-1-1 type and 3-2-1 / 2-2-2 variants on the same base points.
  workspace     40 mm cube at 0.5 mm around the nominal position: points where every
                orientation within +-5 deg roll/pitch keeps all strings in the +-19 mm
                stroke; whether the S1 cylinder lies inside, and the margin.
  trajectory    random motion inside the S1 cylinder (<= 2.5 mm/s, <= 1 deg/s,
                +-10 deg roll/pitch, +-5 deg yaw) sampled every 0.01 s, warm-started,
                noise-free lengths: errors, iterations, jumps to another solution.
  interference  along the same trajectory: string-string and string-handpiece
                distances (exact segment distances) and string capsules against the
                handpiece prism (libccd GJK, MPR depth).
  all           everything above into DIR.
Exit status: 0 done, 2 bad usage, 3 an output could not be written.)";

struct Options {
  std::string cmd, out;
  std::uint32_t seed = 1;
  int samples = 10000;
  double duration = 5000.0;
  bool plots = true;
};

[[noreturn]] void failOutput(const std::string& m) {
  std::cerr << "dentibot-ptm-analysis: cannot write: " << m << "\n";
  std::exit(3);
}

// A progress bar on stderr, redrawn at most every 0.2 s.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)), start_(std::chrono::steady_clock::now()) {}
  void operator()(double f) {
    const auto now = std::chrono::steady_clock::now();
    if (f < 1.0 && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const int w = 30, k = static_cast<int>(f * w);
    const double s = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "\r%-14s [%s%s] %5.1f%%  %6.1f s", label_.c_str(), std::string(static_cast<std::size_t>(k), '#').c_str(),
                 std::string(static_cast<std::size_t>(w - k), '.').c_str(), 100 * f, s);
    if (f >= 1.0) std::fprintf(stderr, "\n");
  }

 private:
  std::string label_;
  std::chrono::steady_clock::time_point start_, last_{};
};

void writeFile(const std::string& path, const std::string& text) {
  std::string why;
  if (!dentibot::tools::writeTextFile(path, text, why)) failOutput(why);
}

void gnuplot(const Options& o, const std::string& script_name, const std::string& script) {
  if (!dentibot::tools::writeGnuplotScript(o.out, script_name, script, o.plots)) failOutput(o.out + "/" + script_name);
}

std::string fmt(double v, int prec = 4) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(prec) << v;
  return s.str();
}

std::string sci(double v) {
  std::ostringstream s;
  s << std::scientific << std::setprecision(3) << v;
  return s.str();
}

// ---------------------------------------------------------------- sensitivity
std::string doSensitivity(const Options& o) {
  SensitivityConfig cfg = defaultSensitivityConfig();
  cfg.samples = o.samples;
  cfg.seed = o.seed;
  const auto types = ptmTypes();
  ProgressBar bar("sensitivity");
  const auto t0 = std::chrono::steady_clock::now();
  const auto rows = runSensitivity(types, ptmNominalPose(), cfg, [&](double f) { bar(f); });
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::ostringstream csv;
  csv << "type,e_mm,pos_max_mm,pos_mean_mm,pos_p99_mm,ori_max_deg,ori_mean_deg,converged,n\n";
  for (const auto& r : rows) {
    csv << r.type << "," << fmt(r.e_mm, 2) << "," << sci(r.pos_max_mm) << "," << sci(r.pos_mean_mm) << ","
        << sci(r.pos_p99_mm) << "," << sci(r.ori_max_deg) << "," << sci(r.ori_mean_deg) << "," << r.converged << ","
        << r.n << "\n";
  }
  writeFile(o.out + "/sensitivity.csv", csv.str());

  // summary.json: nominal pose and the reported point.
  const Eigen::Matrix4d M = ptmNominalPose().matrix();
  std::ostringstream js;
  js << "{\n  \"T_B_A\": [";
  for (int i = 0; i < 4; ++i) {
    js << (i ? ", " : "") << "[";
    for (int j = 0; j < 4; ++j) js << (j ? ", " : "") << fmt(j == 3 && i < 3 ? M(i, j) * 1e3 : M(i, j), 6);
    js << "]";
  }
  js << "],\n  \"T_B_A_units\": \"rotation unit-free, translation mm\",\n"
     << "  \"reported_point\": \"origin of {A}: the file tip at the nominal pose (the tooth's canal entrance)\",\n"
     << "  \"samples_per_level\": " << cfg.samples << ",\n  \"guess_offset_mm\": " << fmt(cfg.guess_offset * 1e3, 1)
     << ",\n  \"seed\": " << cfg.seed << ",\n  \"types\": {";
  for (std::size_t k = 0; k < types.size(); ++k)
    js << (k ? ", " : "") << "\n    \"" << types[k].name << "\": \"" << types[k].description << "\"";
  js << "\n  },\n  \"seconds\": " << fmt(secs, 2) << "\n}\n";
  writeFile(o.out + "/summary.json", js.str());

  std::ostringstream gp;
  gp << "set datafile separator ','\nset terminal pngcairo size 1100,450\nset output 'sensitivity.png'\n"
     << "set multiplot layout 1,2\nset xlabel 'string noise e [mm]'\nset key top left\n"
     << "set ylabel 'position error of the tip [mm]'\nset title 'max (solid), mean (dashed)'\nplot ";
  for (std::size_t k = 0; k < types.size(); ++k) {
    const std::string sel = "(strcol(1) eq '" + types[k].name + "' ? $";
    gp << (k ? ", " : "") << "'sensitivity.csv' every ::1 using 2:" << sel << "3 : NaN) with linespoints lc " << k + 1
       << " title '" << types[k].name << "', '' every ::1 using 2:" << sel << "4 : NaN) with lines dt 2 lc " << k + 1
       << " notitle";
  }
  gp << "\nset ylabel 'orientation error [deg]'\nplot ";
  for (std::size_t k = 0; k < types.size(); ++k) {
    const std::string sel = "(strcol(1) eq '" + types[k].name + "' ? $";
    gp << (k ? ", " : "") << "'sensitivity.csv' every ::1 using 2:" << sel << "6 : NaN) with linespoints lc " << k + 1
       << " title '" << types[k].name << "', '' every ::1 using 2:" << sel << "7 : NaN) with lines dt 2 lc " << k + 1
       << " notitle";
  }
  gp << "\nunset multiplot\n";
  gnuplot(o, "sensitivity.gp", gp.str());

  std::ostringstream md;
  md << "## Error sensitivity\n\n" << cfg.samples << " samples per noise level; true pose at the nominal pose, "
     << "initial guess " << fmt(cfg.guess_offset * 1e3, 0) << " mm away in a random direction; each string length "
     << "perturbed by independent uniform noise in [-e, e]. Position error of the origin of {A} (the file tip at the "
     << "nominal pose); orientation error = angle of R_est R_true^T. Statistics over the converged solves. "
     << rows.size() * static_cast<std::size_t>(cfg.samples) << " solves in " << fmt(secs, 2) << " s.\n\n"
     << "Types: ";
  for (const auto& t : types) md << "**" << t.name << "** " << t.description << "; ";
  md << "\n\n| type | e [mm] | pos max [mm] | pos mean [mm] | pos p99 [mm] | ori max [deg] | ori mean [deg] | converged |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : rows) {
    md << "| " << r.type << " | " << fmt(r.e_mm, 2) << " | " << fmt(r.pos_max_mm, 4) << " | " << fmt(r.pos_mean_mm, 4)
       << " | " << fmt(r.pos_p99_mm, 4) << " | " << fmt(r.ori_max_deg, 3) << " | " << fmt(r.ori_mean_deg, 3) << " | "
       << r.converged << " / " << r.n << " |\n";
  }
  md << "\n![sensitivity](sensitivity.png)\n\n";
  return md.str();
}

// ---------------------------------------------------------------- workspace
std::string doWorkspace(const Options& o) {
  WorkspaceConfig cfg;
  ProgressBar bar("workspace");
  const WorkspaceResult r = runWorkspace(ptmNominalPose(), cfg, [&](double f) { bar(f); });
  const auto n = static_cast<std::size_t>(r.n);
  auto at = [&](int ix, int iy, int iz) {
    return r.inside[(static_cast<std::size_t>(ix) * n + static_cast<std::size_t>(iy)) * n + static_cast<std::size_t>(iz)];
  };
  // Slices: z = -14, 0, +14 mm (across the file axis) and y = 0 (along it).
  const int mid = r.n / 2;
  const int zs[] = {static_cast<int>(std::lround((0.020 - 0.014) / cfg.resolution)), mid,
                    static_cast<int>(std::lround((0.020 + 0.014) / cfg.resolution))};
  const char* zfile[] = {"workspace_slice_z-14.csv", "workspace_slice_z0.csv", "workspace_slice_z+14.csv"};
  for (int k = 0; k < 3; ++k) {
    std::ostringstream csv;
    csv << "x_mm,y_mm,z_mm,inside\n";
    for (int ix = 0; ix < r.n; ++ix)
      for (int iy = 0; iy < r.n; ++iy)
        csv << fmt(r.offset(ix) * 1e3, 1) << "," << fmt(r.offset(iy) * 1e3, 1) << "," << fmt(r.offset(zs[k]) * 1e3, 1)
            << "," << int(at(ix, iy, zs[k])) << "\n";
    writeFile(o.out + "/" + zfile[k], csv.str());
  }
  std::ostringstream csv2;
  csv2 << "x_mm,y_mm,z_mm,inside\n";
  for (int ix = 0; ix < r.n; ++ix)
    for (int iz = 0; iz < r.n; ++iz)
      csv2 << fmt(r.offset(ix) * 1e3, 1) << ",0.0," << fmt(r.offset(iz) * 1e3, 1) << "," << int(at(ix, mid, iz)) << "\n";
  writeFile(o.out + "/workspace_slice_y0.csv", csv2.str());
  std::ostringstream sum;
  sum << "cube_mm,resolution_mm,dexterity_deg,points,inside,fraction,s1_inside,s1_points,s1_points_outside,"
         "s1_geometric_margin_mm,s1_stroke_margin_mm\n"
      << fmt(cfg.cube * 1e3, 1) << "," << fmt(cfg.resolution * 1e3, 2) << "," << fmt(radToDeg(cfg.dexterity), 1) << ","
      << n * n * n << "," << r.inside_count << "," << fmt(r.fraction, 4) << "," << (r.s1_inside ? 1 : 0) << ","
      << r.s1_points << "," << r.s1_points_outside << "," << fmt(r.s1_geometric_margin_m * 1e3, 2) << ","
      << fmt(r.s1_stroke_margin_m * 1e3, 2) << "\n";
  writeFile(o.out + "/workspace.csv", sum.str());

  std::ostringstream gp;
  gp << "set datafile separator ','\nset terminal pngcairo size 1400,380\nset output 'workspace.png'\n"
     << "set multiplot layout 1,4\nset size ratio -1\nset palette defined (0 '#d0d0d0', 1 '#3060c0')\n"
     << "unset colorbox\nset xrange [-20:20]\nset yrange [-20:20]\nset object 1 circle at 0,0 size 6.5 front fs empty border lc rgb 'red' lw 2\n";
  const char* zn[] = {"-14", "0", "+14"};
  for (int k = 0; k < 3; ++k) {
    gp << "set title 'z = " << zn[k] << " mm (S1 circle red)'\nset xlabel 'x [mm]'\nset ylabel 'y [mm]'\n"
       << "plot '" << zfile[k] << "' every ::1 using 1:2:4 with image notitle\n";
  }
  gp << "unset object 1\nset object 2 rect from -6.5,-14 to 6.5,14 front fs empty border lc rgb 'red' lw 2\n"
     << "set title 'y = 0 (along the file axis)'\nset xlabel 'x [mm]'\nset ylabel 'z [mm]'\n"
     << "plot 'workspace_slice_y0.csv' every ::1 using 1:3:4 with image notitle\nunset multiplot\n";
  gnuplot(o, "workspace.gp", gp.str());

  std::ostringstream md;
  md << "## Workspace\n\nCube of " << fmt(cfg.cube * 1e3, 0) << " mm at " << fmt(cfg.resolution * 1e3, 1)
     << " mm (" << n * n * n << " points) centred on the nominal position, axes of {B}. A point is inside when "
     << "every orientation of a " << cfg.dexterity_steps << " x " << cfg.dexterity_steps << " grid of roll and pitch "
     << "within +-" << fmt(radToDeg(cfg.dexterity), 0) << " deg keeps every string within its +-19 mm stroke.\n\n"
     << "| inside | fraction | S1 cylinder inside | S1 points outside | S1 geometric margin | S1 stroke margin |\n"
     << "|---:|---:|---|---:|---:|---:|\n| " << r.inside_count << " | " << fmt(r.fraction, 4) << " | "
     << (r.s1_inside ? "yes" : "no") << " | " << r.s1_points_outside << " / " << r.s1_points << " | "
     << fmt(r.s1_geometric_margin_m * 1e3, 2) << " mm | " << fmt(r.s1_stroke_margin_m * 1e3, 2) << " mm |\n\n"
     << "Geometric margin: distance from the S1 cylinder to the nearest grid point outside the workspace. "
     << "Stroke margin: least remaining stroke of any string over the S1 grid points and the orientation grid.\n\n"
     << "![workspace](workspace.png)\n\n";
  return md.str();
}

// ---------------------------------------------------------------- trajectory
TrajectoryConfig trajectoryConfig(const Options& o) {
  TrajectoryConfig c;
  c.duration = o.duration;
  c.seed = o.seed;
  return c;
}

std::string doTrajectory(const Options& o) {
  const TrajectoryConfig cfg = trajectoryConfig(o);
  ProgressBar bar("trajectory");
  const auto t0 = std::chrono::steady_clock::now();
  const TrajectoryResult r = runTrajectory(ptmNominalPose(), cfg, [&](double f) { bar(f); });
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream csv;
  csv << "t_s,x_mm,y_mm,z_mm,pos_err_mm,ori_err_deg\n";
  for (const auto& s : r.trace)
    csv << fmt(s[0], 2) << "," << fmt(s[1], 4) << "," << fmt(s[2], 4) << "," << fmt(s[3], 4) << "," << sci(s[4]) << ","
        << sci(s[5]) << "\n";
  writeFile(o.out + "/trajectory_trace.csv", csv.str());
  std::ostringstream sum;
  sum << "samples,converged,jumps,max_pos_err_mm,max_ori_err_deg,max_iterations,mean_iterations,max_speed_mm_s\n"
      << r.samples << "," << r.converged << "," << r.jumps << "," << sci(r.max_pos_err_m * 1e3) << ","
      << sci(radToDeg(r.max_ori_err_rad)) << "," << r.max_iterations << "," << fmt(r.mean_iterations, 3) << ","
      << fmt(r.max_speed_seen * 1e3, 3) << "\n";
  writeFile(o.out + "/trajectory.csv", sum.str());
  std::ostringstream gp;
  gp << "set datafile separator ','\nset terminal pngcairo size 1100,450\nset output 'trajectory.png'\n"
     << "set multiplot layout 1,2\nset title 'tip path (1 s samples)'\nset xlabel 'x [mm]'\nset ylabel 'y [mm]'\n"
     << "set zlabel 'z [mm]'\nsplot 'trajectory_trace.csv' every ::1 using 2:3:4 with lines lw 0.5 notitle\n"
     << "set title 'estimation error (1 s samples)'\nset xlabel 't [s]'\nset ylabel 'error'\nset logscale y\n"
     << "plot 'trajectory_trace.csv' every ::1 using 1:($5 > 0 ? $5 : 1e-16) with lines title 'position [mm]', "
     << "'' every ::1 using 1:($6 > 0 ? $6 : 1e-16) with lines title 'orientation [deg]'\nunset multiplot\n";
  gnuplot(o, "trajectory.gp", gp.str());
  std::ostringstream md;
  md << "## Trajectory (singularities, multiple solutions)\n\nRandom motion inside the S1 cylinder for "
     << fmt(cfg.duration, 0) << " s sampled every " << fmt(cfg.dt, 2) << " s (speed <= "
     << fmt(cfg.max_speed * 1e3, 1) << " mm/s, max seen " << fmt(r.max_speed_seen * 1e3, 2)
     << " mm/s; angular speed <= 1 deg/s; roll/pitch within +-10 deg, yaw within +-5 deg); each estimate "
     << "warm-started from the previous one; noise-free lengths. " << r.samples << " solves in " << fmt(secs, 2)
     << " s.\n\n| samples | converged | jumps | max position error | max orientation error | max iterations | mean iterations |\n"
     << "|---:|---:|---:|---:|---:|---:|---:|\n| " << r.samples << " | " << r.converged << " | " << r.jumps << " | "
     << sci(r.max_pos_err_m * 1e3) << " mm | " << sci(radToDeg(r.max_ori_err_rad)) << " deg | " << r.max_iterations
     << " | " << fmt(r.mean_iterations, 2) << " |\n\nA jump is an estimate more than 1 um or 1e-5 rad from the truth.\n\n"
     << "![trajectory](trajectory.png)\n\n";
  return md.str();
}

// ---------------------------------------------------------------- interference
std::string doInterference(const Options& o) {
  const TrajectoryConfig cfg = trajectoryConfig(o);
  const double string_radius = 0.25e-3;
  ProgressBar bar("interference");
  const InterferenceResult r = runInterference(ptmNominalPose(), cfg, string_radius, [&](double f) { bar(f); });
  std::ostringstream csv;
  csv << "pair,kind,min_mm,q1_mm,median_mm,q3_mm,max_mm,samples\n";
  for (const auto& p : r.pairs)
    csv << p.name << "," << (p.string_string ? "string-string" : "string-edge") << "," << fmt(p.min_m * 1e3, 3) << ","
        << fmt(p.quantile(0.25) * 1e3, 2) << "," << fmt(p.quantile(0.5) * 1e3, 2) << "," << fmt(p.quantile(0.75) * 1e3, 2)
        << "," << fmt(p.max_m * 1e3, 3) << "," << p.count << "\n";
  writeFile(o.out + "/interference.csv", csv.str());
  std::ostringstream caps;
  caps << "string,capsule_radius_mm,samples_intersecting_prism,max_penetration_mm\n";
  for (int i = 0; i < 6; ++i)
    caps << "s" << i + 1 << "," << fmt(string_radius * 1e3, 2) << "," << r.capsule_hits[static_cast<std::size_t>(i)]
         << "," << fmt(r.max_penetration_m[static_cast<std::size_t>(i)] * 1e3, 3) << "\n";
  writeFile(o.out + "/interference_capsules.csv", caps.str());
  std::ostringstream gp;
  gp << "set datafile separator ','\nset terminal pngcairo size 1400,450\nset output 'interference.png'\n"
     << "set style fill empty\nset boxwidth 0.5\nset bmargin 5\nset xtics rotate by 90 right font ',9'\nunset key\nset ylabel 'distance [mm]'\n"
     << "set title 'min / quartiles / max over the trajectory'\nset yrange [0:*]\n"
     << "plot 'interference.csv' every ::1 using 0:4:3:7:6:xtic(1) with candlesticks whiskerbars notitle, "
     << "'' every ::1 using 0:5:5:5:5 with candlesticks lc rgb 'black' notitle\n";
  gnuplot(o, "interference.gp", gp.str());
  std::ostringstream md;
  md << "## Interference\n\nAlong the trajectory above: exact segment-segment distances between the strings (15 pairs) "
     << "and between each string and the four side edges of the handpiece prism on its own side (24 pairs); libccd GJK "
     << "for the intersection of each string as a capsule of radius " << fmt(string_radius * 1e3, 2)
     << " mm with the prism (MPR for the depth when it does). Prism: hexagonal, circumradius "
     << fmt(r.prism.circumradius * 1e3, 1) << " mm, height " << fmt(r.prism.height * 1e3, 0) << " mm, its axis the file "
     << "axis, its bottom " << fmt((r.prism.axis_point_B.z() - ptmNominalPose().t.z()) * 1e3, 0)
     << " mm above the nominal tip. At the nominal pose the nearest string passes "
     << fmt(r.nominal_axis_clearance_m * 1e3, 2) << " mm from the prism's axis.\n\n"
     << "Smallest string-string distance: **" << fmt(r.min_string_string_m * 1e3, 3) << " mm**; smallest string-edge "
     << "distance: **" << fmt(r.min_string_edge_m * 1e3, 3) << " mm**; samples with a string capsule inside the prism: ";
  long hits = 0;
  for (long h : r.capsule_hits) hits += h;
  md << "**" << hits << "** of " << r.samples * 6 << ".\n\n| pair | min [mm] | q1 | median | q3 | max [mm] |\n|---|---:|---:|---:|---:|---:|\n";
  for (const auto& p : r.pairs)
    md << "| " << p.name << " | " << fmt(p.min_m * 1e3, 3) << " | " << fmt(p.quantile(0.25) * 1e3, 2) << " | "
       << fmt(p.quantile(0.5) * 1e3, 2) << " | " << fmt(p.quantile(0.75) * 1e3, 2) << " | " << fmt(p.max_m * 1e3, 2) << " |\n";
  md << "\nQuartiles from 0.01 mm bins. Pair names: sI-sJ strings I and J; sI-eK string I and prism edge K (edge K at "
     << "(K-1) x 60 deg about z_B from +x_B).\n\n![interference](interference.png)\n\n";
  return md.str();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"dentibot-ptm-analysis: the PTM design analyses of SPEC 5.1 (CSV, PNG, Markdown)", "dentibot-ptm-analysis"};
  app.add_option("COMMAND", o.cmd, "sensitivity | workspace | trajectory | interference | all")
      ->required()
      ->check(CLI::IsMember({"sensitivity", "workspace", "trajectory", "interference", "all"}));
  app.add_option("--out", o.out, "output folder (created)")->required();
  dentibot::cli::addSeed(app, o.seed);
  app.add_option("--samples", o.samples, "sensitivity samples per noise level")
      ->check(dentibot::cli::Integer(1, 10000000))
      ->capture_default_str();
  // At least one 0.01 s trajectory sample, at most a day of motion.
  app.add_option("--duration", o.duration, "trajectory length, s")->check(dentibot::cli::Number(1.0, 86400.0))->capture_default_str();
  bool no_plots = false;
  app.add_flag("--no-plots", no_plots, "skip gnuplot");
  app.footer(kCommands);
  return dentibot::cli::runProgram(app, argc, argv, [&]() -> int {
  o.plots = !no_plots;
  std::string why;
  if (!dentibot::tools::makeDirectories(o.out, why)) failOutput(why);
  std::string md = "# PTM design analyses\n\nMade by `dentibot-ptm-analysis " + o.cmd + " --out DIR --seed " +
                   std::to_string(o.seed) + (o.samples != 10000 ? " --samples " + std::to_string(o.samples) : "") +
                   (o.duration != 5000.0 ? " --duration " + fmt(o.duration, 0) : "") +
                   "`. Nominal pose T_B_A and its justification: docs/ptm-nominal-pose.md.\n\n";
  const bool all = o.cmd == "all";
  bool known = all;
  if (all || o.cmd == "sensitivity") md += doSensitivity(o), known = true;
  if (all || o.cmd == "workspace") md += doWorkspace(o), known = true;
  if (all || o.cmd == "trajectory") md += doTrajectory(o), known = true;
  if (all || o.cmd == "interference") md += doInterference(o), known = true;
  (void)known;
  writeFile(o.out + "/" + (all ? std::string("summary.md") : o.cmd + ".md"), md);
  std::cout << "wrote " << o.out << "/" << (all ? "summary.md" : o.cmd + ".md") << "\n";
  return 0;
  });
}
