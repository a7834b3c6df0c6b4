// dentibot-blackbox: reads a black box (docs/blackbox.md) written by
// `dentibot run` or `dentibot sim --blackbox`.
//   dentibot-blackbox FILE info [--config]   header, duration, gaps, CRC failures, the run's verdicts
//   dentibot-blackbox FILE csv [--fields LIST] [--every N] [--out CSV]
//                                            chosen fields of every tick (default: all; LIST names
//                                            fields or groups: arm,out.verdict,wrench_gauge)
//   dentibot-blackbox FILE plot --out DIR    DIR/blackbox.csv and gnuplot PNGs: force and torque against
//                                            the S2 limits, depth against the canal length, the state
//                                            and verdict timeline
//   dentibot-blackbox --layout               the tick record's layout (docs/blackbox.md's table)
// Exit status: 0; 1 (info) the record is damaged: CRC failures, gaps or a cut record; 2 bad usage or
// not a readable black box; 3 an output could not be written.
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "dentibot/cli/options.h"
#include "dentibot/firmware/blackbox/blackbox_file.h"
#include "dentibot/firmware/blackbox/config_text.h"
#include "dentibot/fsm/procedure_state_machine.h"
#include "dentibot/fsm/safety_supervisor.h"
#include "line_file_writer.h"
#include "report_output.h"

namespace {

using namespace dentibot;
using namespace dentibot::firmware::blackbox;

constexpr int kExitDamaged = 1;
constexpr int kExitUsage = 2;
constexpr int kExitOutput = 3;

// Every field's CSV column name, in file order (the record's layout).
std::vector<std::string> columnNames(const std::vector<TickField>& layout) {
  std::vector<std::string> names;
  for (const TickField& f : layout) names.push_back(f.name);
  return names;
}

bool openOrReport(const std::string& path, BlackBoxReader& reader) {
  std::string why;
  if (reader.open(path, why)) return true;
  std::fprintf(stderr, "dentibot-blackbox: %s\n", why.c_str());
  return false;
}

std::string isoTime(std::int64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char b[40];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return b;
}

// The values the plots need from the header's configuration.
struct Limits {
  double force_N = 0, torque_Nm = 0, canal_length_m = 0;
};

Limits limitsOf(const FileHeader& h) {
  Limits l;
  RecordedConfiguration c;
  std::string why;
  if (!configurationFromText(h.configuration, c, why)) return l;
  l.force_N = c.controller.supervisor.apical_force_limit;
  l.torque_Nm = c.controller.supervisor.axial_torque_limit;
  l.canal_length_m = c.has_canal ? c.canal.length_mm * 1e-3 : 0.0;
  return l;
}

int info(const std::string& path, bool show_config) {
  BlackBoxReader reader;
  if (!openOrReport(path, reader)) return kExitUsage;
  const FileHeader& h = reader.header();
  std::printf("black box %s (version %u.%u)\n", path.c_str(), h.version_major, h.version_minor);
  std::printf("  recorded by   %s\n  build         %s\n  started       %s\n", h.producer.c_str(), h.build.c_str(),
              isoTime(h.wall_start_ns).c_str());
  std::printf("  tick          %.3f ms (%.0f Hz), %u bytes per record\n", static_cast<double>(h.period_ns) * 1e-6,
              1e9 / static_cast<double>(h.period_ns), h.record_size);
  TickRecord r;
  std::int64_t t0 = 0, t1 = 0;
  bool first = true;
  std::uint64_t freeze_ticks = 0, hrc_ticks = 0, recorder_lost = 0;
  std::uint8_t last_verdict = 0, last_reason = 0, last_state = 0;
  std::vector<std::string> gaps;
  std::uint64_t prev_tick = 0;
  while (reader.next(r)) {
    const std::int64_t t = r.task_now_ns[0];
    if (first) t0 = t;
    if (!first && r.tick != prev_tick + 1 && gaps.size() < 10) {
      gaps.push_back("after tick " + std::to_string(prev_tick) + ": " + std::to_string(r.tick - prev_tick - 1) +
                     " ticks missing");
    }
    first = false;
    prev_tick = r.tick;
    t1 = t;
    if (r.verdict == static_cast<std::uint8_t>(fsm::SafetyVerdict::kFreeze)) ++freeze_ticks;
    if (r.verdict == static_cast<std::uint8_t>(fsm::SafetyVerdict::kHrc)) ++hrc_ticks;
    if (r.recorder_dropped > recorder_lost) recorder_lost = r.recorder_dropped;
    last_verdict = r.verdict;
    last_reason = r.reason;
    last_state = r.state;
  }
  const ReadReport& rep = reader.report();
  if (rep.records == 0) {
    std::printf("  no whole tick record\n");
  } else {
    std::printf("  ticks         %" PRIu64 "..%" PRIu64 ": %" PRIu64 " records over %.2f s\n", rep.first_tick, rep.last_tick,
                rep.records, static_cast<double>(t1 - t0) * 1e-9);
    std::printf("  verdicts      %" PRIu64 " ticks HRC, %" PRIu64 " FREEZE; at the end %s (%s), state %s\n", hrc_ticks,
                freeze_ticks, fsm::toString(static_cast<fsm::SafetyVerdict>(last_verdict)),
                fsm::toString(static_cast<fsm::SafetyReason>(last_reason)),
                fsm::toString(static_cast<fsm::ProcedureState>(last_state)));
  }
  std::printf("  integrity     %" PRIu64 " CRC failures, %" PRIu64 " gaps (%" PRIu64 " ticks missing), %" PRIu64
              " bytes of a cut record at the end; the recorder reported %" PRIu64 " records lost\n",
              rep.crc_failures, rep.gaps, rep.missing_ticks, rep.trailing_bytes, recorder_lost);
  for (const std::string& g : gaps) std::printf("    gap %s\n", g.c_str());
  if (show_config) std::printf("configuration:\n%s", h.configuration.c_str());
  const bool damaged = rep.crc_failures > 0 || rep.gaps > 0 || rep.trailing_bytes > 0 || recorder_lost > 0;
  return damaged ? kExitDamaged : 0;
}

// The columns `fields` chooses: a name, or a group (every "group.*").
bool chooseColumns(const std::vector<std::string>& names, const std::string& fields, std::vector<std::size_t>& out,
                   std::string& why) {
  out.clear();
  if (fields.empty()) {
    for (std::size_t i = 0; i < names.size(); ++i) out.push_back(i);
    return true;
  }
  std::stringstream ss(fields);
  std::string f;
  while (std::getline(ss, f, ',')) {
    bool any = false;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == f || names[i].rfind(f + ".", 0) == 0 || names[i].rfind(f + "_", 0) == 0) {
        out.push_back(i);
        any = true;
      }
    }
    if (!any) {
      why = "--fields: no field or group \"" + f + "\" (dentibot-blackbox FILE csv --list shows them)";
      return false;
    }
  }
  return true;
}

std::string join(const std::vector<std::string>& v, const std::vector<std::size_t>& idx) {
  std::string s;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    if (k > 0) s += ',';
    s += v[idx[k]];
  }
  return s;
}

// The chosen fields' values of one record, read from its encoding.
std::string row(const TickRecord& r, const std::vector<TickField>& layout, const std::vector<std::size_t>& idx,
                std::vector<std::uint8_t>& buf) {
  encodeTick(r, buf.data());
  std::string s;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    if (k > 0) s += ',';
    s += fieldValue(buf.data(), layout[idx[k]]);
  }
  return s;
}

int csv(const std::string& path, const std::string& fields, std::uint64_t every, const std::string& out, bool list) {
  const std::vector<TickField> layout = tickFieldLayout();
  const std::vector<std::string> names = columnNames(layout);
  std::vector<std::uint8_t> buf(tickRecordSize());
  if (list) {
    for (const std::string& n : names) std::printf("%s\n", n.c_str());
    return 0;
  }
  std::vector<std::size_t> idx;
  std::string why;
  if (!chooseColumns(names, fields, idx, why)) {
    std::fprintf(stderr, "dentibot-blackbox: %s\n", why.c_str());
    return kExitUsage;
  }
  BlackBoxReader reader;
  if (!openOrReport(path, reader)) return kExitUsage;
  // To the file (never over an existing one), or to standard output.
  tools::LineFileWriter w("dentibot-blackbox", "CSV");
  if (!out.empty() && !w.open(out)) return kExitOutput;
  const auto emit = [&](const std::string& line) {
    if (!out.empty()) return w.write(line);
    if (std::fputs(line.c_str(), stdout) >= 0 && std::fputc('\n', stdout) != EOF) return true;
    std::fprintf(stderr, "dentibot-blackbox: writing the CSV to standard output: %s\n", std::strerror(errno));
    return false;
  };
  if (!emit(join(names, idx))) return kExitOutput;
  TickRecord r;
  while (reader.next(r)) {
    if (r.tick % every != 0) continue;
    if (!emit(row(r, layout, idx, buf))) return kExitOutput;
  }
  if (!out.empty() && !w.close()) return kExitOutput;
  if (out.empty() && std::fflush(stdout) != 0) {
    std::fprintf(stderr, "dentibot-blackbox: writing the CSV to standard output: %s\n", std::strerror(errno));
    return kExitOutput;
  }
  const ReadReport& rep = reader.report();
  if (rep.crc_failures > 0 || rep.gaps > 0 || rep.trailing_bytes > 0) {
    std::fprintf(stderr, "dentibot-blackbox: %s: %" PRIu64 " CRC failures, %" PRIu64 " gaps, %" PRIu64
                 " bytes of a cut record (dentibot-blackbox FILE info)\n",
                 path.c_str(), rep.crc_failures, rep.gaps, rep.trailing_bytes);
  }
  return 0;
}

int plot(const std::string& path, const std::string& dir, bool run_gnuplot) {
  BlackBoxReader reader;
  if (!openOrReport(path, reader)) return kExitUsage;
  std::string why;
  if (!tools::makeDirectories(dir, why)) {
    std::fprintf(stderr, "dentibot-blackbox: --out %s: %s\n", dir.c_str(), why.c_str());
    return kExitOutput;
  }
  const Limits lim = limitsOf(reader.header());
  std::string text = "t_s,apical_force_N,force_limit_N,axial_torque_mNm,torque_limit_mNm,depth_mm,canal_length_mm,"
                     "desired_force_N,state,verdict,reason\n";
  TickRecord r;
  std::int64_t t0 = 0;
  bool first = true;
  while (reader.next(r)) {
    if (first) t0 = r.task_now_ns[0];
    first = false;
    char line[320];
    std::snprintf(line, sizeof line, "%.4f,%.5f,%.3f,%.5f,%.3f,%.4f,%.3f,%.3f,%u,%u,%u\n",
                  static_cast<double>(r.task_now_ns[0] - t0) * 1e-9, -r.wrench_F[2], lim.force_N,
                  std::fabs(r.wrench_F[5]) * 1e3, lim.torque_Nm * 1e3, r.depth_m * 1e3, lim.canal_length_m * 1e3,
                  r.desired_force_N, r.state, r.verdict, r.reason);
    text += line;
  }
  if (first) {
    std::fprintf(stderr, "dentibot-blackbox: %s: no whole tick record to plot\n", path.c_str());
    return kExitUsage;
  }
  if (!tools::writeTextFile(dir + "/blackbox.csv", text, why)) {
    std::fprintf(stderr, "dentibot-blackbox: %s\n", why.c_str());
    return kExitOutput;
  }
  // The state axis names SPEC 8's states; the verdict 0 OK, 1 HRC, 2 FREEZE.
  std::string ytics;
  for (int s = 0; s <= static_cast<int>(fsm::ProcedureState::kFrozen); ++s) {
    ytics += std::string(s > 0 ? ", " : "") + "\"" + fsm::toString(static_cast<fsm::ProcedureState>(s)) + "\" " +
             std::to_string(s);
  }
  const std::string script =
      "set datafile separator ','\n"
      "set terminal pngcairo size 1200,420 noenhanced\n"
      "set key top left\nset grid\nset xlabel 't [s]'\nset offsets 0, 0, 1.5, 0.5\n"
      "set output 'force_torque.png'\n"
      "set title 'Contact load on the file against the S2 limits (" + path + ")'\n"
      "set ylabel 'apical force [N] / axial torque [mN*m]'\n"
      "plot 'blackbox.csv' using 1:2 skip 1 with lines title 'apical force [N]', "
      "'' using 1:3 skip 1 with lines dt 2 lw 2 title 'S2 force limit', "
      "'' using 1:4 skip 1 with lines title 'axial torque [mN*m]', "
      "'' using 1:5 skip 1 with lines dt 2 lw 2 title 'S2 torque limit'\n"
      "set output 'depth.png'\n"
      "set title 'Insertion depth against the canal length'\n"
      "set ylabel 'depth [mm]'\n"
      "plot 'blackbox.csv' using 1:6 skip 1 with lines title 'measured depth', "
      "'' using 1:7 skip 1 with lines dt 2 lw 2 title 'canal length'\n"
      "set output 'states.png'\n"
      "set terminal pngcairo size 1200,480 noenhanced\n"
      "set title 'Procedure state and supervisor verdict'\n"
      "set ylabel ''\nset offsets 0, 0, 0, 0\nset yrange [-0.3:" + std::to_string(static_cast<int>(fsm::ProcedureState::kFrozen)) + ".3]\nset ytics (" + ytics + ")\n"
      "set y2tics ('OK' 0, 'HRC' 1, 'FREEZE' 2)\nset y2range [-0.2:2.2]\n"
      "plot 'blackbox.csv' using 1:9 skip 1 with steps lw 2 title 'state', "
      "'' using 1:10 skip 1 axes x1y2 with steps title 'verdict'\n";
  if (!tools::writeGnuplotScript(dir, "blackbox.gp", script, run_gnuplot)) return kExitOutput;
  std::printf("wrote %s/blackbox.csv, blackbox.gp%s\n", dir.c_str(),
              run_gnuplot ? ", force_torque.png, depth.png, states.png" : "");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dentibot-blackbox: reads a black box of dentibot run or dentibot sim --blackbox (docs/blackbox.md)",
               "dentibot-blackbox"};
  app.footer(
      "Exit status: 0; 1 (info) the record is damaged (CRC failures, gaps, a cut record, records lost); 2 bad usage\n"
      "or not a readable black box; 3 an output could not be written.");
  std::string path;
  app.add_option("FILE", path, "the black box");
  bool layout = false;
  app.add_flag("--layout", layout, "print the tick record's layout (offset, type, field) as a Markdown table and stop");
  app.require_subcommand(0, 1);
  bool show_config = false;
  CLI::App* info_cmd = app.add_subcommand("info", "header, duration, gaps, CRC failures, the run's verdicts");
  info_cmd->add_flag("--config", show_config, "also print the controller's configuration as recorded");
  std::string fields, csv_out;
  std::uint64_t every = 1;
  bool list = false;
  CLI::App* csv_cmd = app.add_subcommand("csv", "chosen fields of every tick as CSV");
  csv_cmd->add_option("--fields", fields, "comma-separated fields or groups (default: every field)");
  csv_cmd->add_option("--every", every, "one row every N ticks")->check(cli::Integer(1, 1000000))->capture_default_str();
  csv_cmd->add_option("--out", csv_out, "the CSV file (default: standard output; an existing file is not overwritten)");
  csv_cmd->add_flag("--list", list, "list the field names and stop");
  std::string plot_dir;
  bool no_gnuplot = false;
  CLI::App* plot_cmd = app.add_subcommand("plot", "CSV and gnuplot PNGs of force/torque, depth and the state timeline");
  plot_cmd->add_option("--out", plot_dir, "the output folder")->required();
  plot_cmd->add_flag("--no-gnuplot", no_gnuplot, "write the CSV and the script without running gnuplot");
  return cli::runProgram(app, argc, argv, [&]() -> int {
    if (layout) {
      std::printf("| offset | type | field |\n|---:|---|---|\n");
      std::printf("| 0 | char[4] | \"DBTK\" |\n");
      for (const TickField& f : tickFieldLayout()) std::printf("| %zu | %s | %s |\n", f.offset, toString(f.type), f.name.c_str());
      std::printf("| %zu | u32 | CRC-32 of bytes 0..%zu |\n", tickRecordSize() - 4, tickRecordSize() - 5);
      return 0;
    }
    if (path.empty()) {
      std::fprintf(stderr, "dentibot-blackbox: give the black box FILE and info, csv or plot (dentibot-blackbox --help)\n");
      return kExitUsage;
    }
    if (!*info_cmd && !*csv_cmd && !*plot_cmd) {
      std::fprintf(stderr, "dentibot-blackbox: %s: say what to do with it: info, csv or plot\n", path.c_str());
      return kExitUsage;
    }
    if (*info_cmd) return info(path, show_config);
    if (*csv_cmd) return csv(path, fields, every, csv_out, list);
    if (*plot_cmd) return plot(path, plot_dir, !no_gnuplot);
    return kExitUsage;
  });
}
