#include "stickslip/reduction/bank.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/depth.hpp"

namespace stickslip::reduction {

namespace {

constexpr int kMaxDepths = 40;

double depth_number(const std::string& spec, const std::string& s) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (...) {
    used = 0;
  }
  if (used != s.size() || s.empty() || !std::isfinite(v) || !(v > 0))
    throw InputError("--depths", "'" + spec + "': '" + s + "' is not a positive depth in metres");
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

std::string metres(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g m", v);
  return b;
}

std::string dir_name(double depth) { return "depth-" + std::to_string(std::lround(depth)) + "m"; }

}  // namespace

std::vector<double> parse_depths(const std::string& spec) {
  std::vector<double> d;
  if (spec.find(':') != std::string::npos) {
    const auto p = split(spec, ':');
    if (p.size() != 3)
      throw InputError("--depths", "'" + spec + "': expected FROM:TO:STEP, e.g. 1000:3000:250");
    const double from = depth_number(spec, p[0]), to = depth_number(spec, p[1]),
                 step = depth_number(spec, p[2]);
    if (to < from) throw InputError("--depths", "'" + spec + "': TO is below FROM");
    const double count = std::floor((to - from) / step + 1e-9) + 1;
    if (count > kMaxDepths)
      throw InputError("--depths", "'" + spec + "' gives " + std::to_string(static_cast<long>(count)) +
                                       " depths; at most " + std::to_string(kMaxDepths));
    for (int i = 0; i < static_cast<int>(count); ++i) d.push_back(from + i * step);
  } else {
    for (const auto& s : split(spec, ',')) d.push_back(depth_number(spec, s));
    if (d.size() > kMaxDepths)
      throw InputError("--depths", "'" + spec + "': at most " + std::to_string(kMaxDepths) + " depths");
  }
  if (d.empty()) throw InputError("--depths", "'" + spec + "': no depth");
  return d;
}

BankResult commission_bank(const std::string& config_path, const std::vector<double>& depths,
                           const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const ConfigDoc doc = ConfigDoc::load(config_path);
  const auto well = plant::well_at_depth(plant::load_well_config(doc.root()));
  BankResult b;
  b.config_path = config_path;
  // 1. every depth checked before any commissioning: reachable, distinct strings
  b.members.push_back({well->own_depth(), well->own_depth(), true, {}});
  for (double req : depths) {
    double got = 0;
    try {
      got = well->at(req).string_length;
    } catch (const InputError& e) {
      throw InputError("--depths", std::string(e.what()));
    }
    b.members.push_back({req, got, false, {}});
  }
  std::stable_sort(b.members.begin(), b.members.end(),
                   [](const BankMember& x, const BankMember& y) { return x.depth < y.depth; });
  std::vector<BankMember> uniq;
  for (auto& m : b.members) {
    if (!uniq.empty() && std::abs(uniq.back().depth - m.depth) < 1e-6) {
      if (!(uniq.back().own || m.own))
        throw InputError("--depths", metres(uniq.back().requested) + " and " + metres(m.requested) +
                                         " give the same string (" + metres(m.depth) +
                                         " in whole elements)");
      uniq.back().own = true;  // a requested depth equal to the config's own: that one
      continue;
    }
    uniq.push_back(std::move(m));
  }
  b.members = std::move(uniq);
  // 2. one commissioning per depth, the own string as the config gives it
  for (auto& m : b.members) {
    const std::string tag = m.own ? "" : " @" + std::to_string(std::lround(m.depth)) + " m";
    const Progress p = [&](const std::string& s, int d, int t) {
      if (progress) progress(s + tag, d, t);
    };
    try {
      m.result = commission(config_path, p, m.own ? 0.0 : m.depth);
    } catch (const InputError& e) {  // which member failed
      throw InputError("--depths", "at " + metres(m.depth) + ": " + e.what());
    }
  }
  b.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return b;
}

model::Bank bank_index(const BankResult& b) {
  model::Bank k;
  for (const auto& m : b.members) {
    const model::Artifact& a = m.result.artifact;
    if (m.own) {
      k.config_name = a.config_name;
      k.config_hash = a.config_hash;
      k.own_depth = m.depth;
    }
    k.models.push_back({m.depth, m.own ? "." : dir_name(m.depth), a.config_hash,
                        a.nonlinear.order(), m.result.expected_period, a.fit_percent});
  }
  return k;
}

std::string bank_report(const BankResult& b) {
  std::ostringstream o;
  o << "# Model bank over bit depth\n\nGenerated by `stickslip commission " << b.config_path
    << " --depths ...` in " << static_cast<long>(std::lround(b.total_seconds))
    << " s (wall). One reduced model per depth: the string cut or extended at the top "
       "(plant::well_at_depth); each row is an ordinary commissioning (its report.md is in its "
       "directory).\n\n";
  o << "| depth [m] | directory | full states | method | order | first fixed-top mode period [s] "
       "| stick-slip period full / reduced [s] | mean validation fit [%] | commission [s] |\n";
  o << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : b.members) {
    const auto& r = m.result;
    double pf = 0, pr = 0;
    if (!r.models.empty())
      for (const auto& c : r.models[0].cases)
        if (c.stick_full) pf = c.period_full, pr = c.period_red;
    char line[400];
    std::snprintf(line, sizeof line, "| %.0f%s | %s | %d | %s | %d | %.2f | %.2f / %.2f | %.1f | %.1f |\n",
                  m.depth, m.own ? " (config)" : "", m.own ? "." : dir_name(m.depth).c_str(),
                  r.full_order, r.artifact.method.c_str(), r.artifact.nonlinear.order(),
                  r.expected_period, pf, pr, r.artifact.fit_percent, r.total_seconds);
    o << line;
  }
  return o.str();
}

bool write_bank_outputs(const BankResult& b, const std::string& dir, std::string* warn,
                        bool draw) {
  namespace fs = std::filesystem;
  bool plots = true;
  for (const auto& m : b.members) {
    const fs::path d = m.own ? fs::path(dir) : fs::path(dir) / dir_name(m.depth);
    fs::create_directories(d);
    std::string w;
    if (!write_outputs(m.result, d.string(), &w, draw)) {
      plots = false;
      if (warn) *warn = w;
    }
  }
  write_file_atomic(fs::path(dir) / model::kBankFileName, model::bank_text(bank_index(b)));
  write_file_atomic(fs::path(dir) / "bank.md", bank_report(b));
  return plots;
}

}  // namespace stickslip::reduction
