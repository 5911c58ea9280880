#include "shoal/sweep/results.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "shoal/runtime/json.hpp"
#include "shoal/runtime/json_value.hpp"
#include "shoal/sweep/figures.hpp"
#include "shoal/sweep/scenario_path.hpp"
#include "shoal/sweep/stats.hpp"

namespace shoal::sweep {
namespace fs = std::filesystem;
using runtime::ConfigError;
using runtime::Json;
using runtime::JsonValue;

namespace {

std::string Slurp(const std::string& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  *ok = static_cast<bool>(in);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

JsonValue ParseFile(const std::string& path) {
  bool ok = false;
  const std::string text = Slurp(path, &ok);
  if (!ok) throw ConfigError(path + ": cannot open the file");
  try {
    return JsonValue::Parse(text);
  } catch (const runtime::JsonParseError& e) {
    throw ConfigError(path + ":" + e.what() + " (not valid JSON)");
  }
}

// The value at a path (scenario_path.hpp syntax) in a JSON document, or nullptr.
const JsonValue* AtPath(const JsonValue& root, const std::string& path) {
  const JsonValue* cur = &root;
  for (const auto& step : ParsePath(path)) {
    if (!step.key.empty()) {
      if (!cur->IsObject()) return nullptr;
      cur = cur->Find(step.key);
      if (!cur) return nullptr;
    }
    for (const auto& sel : step.selectors) {
      if (cur->type() == JsonValue::Type::kArray) {
        char* end = nullptr;
        const unsigned long i = std::strtoul(sel.c_str(), &end, 10);
        if (!end || *end || i >= cur->items().size()) return nullptr;
        cur = &cur->items()[i];
      } else if (cur->IsObject()) {
        cur = cur->Find(sel);
        if (!cur) return nullptr;
      } else {
        return nullptr;
      }
    }
  }
  return cur;
}


std::string MetricValue(const Metric& m, const JsonValue& summary) {
  if (m.kind == "event") {
    const JsonValue* tl = summary.Find("timeline");
    if (!tl || tl->type() != JsonValue::Type::kArray) return "";
    for (const auto& e : tl->items()) {  // in time order
      const JsonValue* v = e.Find("vehicle");
      const JsonValue* ev = e.Find("event");
      const JsonValue* t = e.Find("sim_s");
      if (v && ev && t && v->text() == m.vehicle && ev->text().find(m.match) != std::string::npos) return t->text();
    }
    return "";
  }
  const JsonValue* v = AtPath(summary, m.path);
  if (!v || v->type() != JsonValue::Type::kNumber) return "";
  return v->text();
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

bool ToNumber(const std::string& s, double* x) {
  if (s.empty()) return false;
  char* end = nullptr;
  *x = std::strtod(s.c_str(), &end);
  return end && *end == 0 && std::isfinite(*x);
}

struct Tally {
  long runs{0}, successes{0}, aborted{0};
  std::vector<long> passed;                 // per assertion
  std::vector<std::vector<double>> metrics;  // per metric, the values present
};

Tally TallyOf(const Plan& p, const std::vector<const RunRecord*>& runs) {
  Tally t;
  t.passed.assign(p.assertions.size(), 0);
  t.metrics.assign(p.metrics.size(), {});
  for (const RunRecord* r : runs) {
    ++t.runs;
    t.successes += r->success;
    t.aborted += r->result.exit_code == 4;
    for (std::size_t a = 0; a < r->assertions.size(); ++a) t.passed[a] += r->assertions[a] == "pass";
    for (std::size_t m = 0; m < r->metrics.size(); ++m) {
      double x = 0;
      if (ToNumber(r->metrics[m], &x)) t.metrics[m].push_back(x);
    }
  }
  return t;
}

void AddRate(Json& j, long k, long n) {
  j.Key("runs").Int(n);
  j.Key("successes").Int(k);
  j.Key("success_rate");
  n > 0 ? j.Num(static_cast<double>(k) / static_cast<double>(n)) : j.Null();
  const auto [lo, hi] = WilsonInterval(k, n);
  Json w = Json::Array();
  w.Num(lo).Num(hi);
  j.Key("wilson95").Add(w);
}

Json MetricStats(const std::vector<double>& v) {
  Json s = Json::Object();
  s.Key("n").Int(static_cast<std::int64_t>(v.size()));
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.Key("mean").Num(sum / static_cast<double>(v.size()));
  s.Key("min").Num(Quantile(v, 0.0));
  for (const auto& [name, q] : std::vector<std::pair<const char*, double>>{
           {"p05", 0.05}, {"p25", 0.25}, {"p50", 0.5}, {"p75", 0.75}, {"p95", 0.95}}) {
    s.Key(name).Num(Quantile(v, q));
  }
  s.Key("max").Num(Quantile(v, 1.0));
  return s;
}

}  // namespace

std::string ResultJson(const Plan& p, int index, const RunStatus& r) {
  Json j = Json::Object();
  j.Key("campaign_id").Str(p.id);
  j.Key("index").Int(index);
  j.Key("run").Str(p.RunName(index));
  j.Key("exit_code").Int(r.exit_code);
  j.Key("status").Str(r.status);
  j.Key("wall_s").Num(r.wall_s);
  return j.str() + "\n";
}

bool ReadResult(const std::string& run_dir, const Plan& p, RunStatus* r, std::string* other_id) {
  bool ok = false;
  const std::string text = Slurp(run_dir + "/result.json", &ok);
  if (!ok) return false;
  try {
    const JsonValue j = JsonValue::Parse(text);
    const JsonValue* id = j.Find("campaign_id");
    const JsonValue* code = j.Find("exit_code");
    const JsonValue* status = j.Find("status");
    const JsonValue* wall = j.Find("wall_s");
    if (!id || !code || !status || !wall) return false;
    if (id->text() != p.id) {
      if (other_id) *other_id = id->text();
      return false;
    }
    r->exit_code = std::stoi(code->text());
    r->status = status->text();
    r->wall_s = std::strtod(wall->text().c_str(), nullptr);
    return fs::exists(run_dir + "/summary.json");
  } catch (const std::exception&) {
    return false;
  }
}

RunRecord ReadRunRecord(const Plan& p, int index, const std::string& run_dir, const RunStatus& r) {
  RunRecord rec;
  rec.index = index;
  rec.name = p.RunName(index);
  rec.cell = index / p.seeds;
  rec.seed = p.SeedOf(index);
  rec.result = r;
  const JsonValue s = ParseFile(run_dir + "/summary.json");
  std::map<std::string, bool> passed;
  if (const JsonValue* as = s.Find("assertions"); as && as->type() == JsonValue::Type::kArray) {
    for (const auto& a : as->items()) {
      const JsonValue* n = a.Find("name");
      const JsonValue* ok = a.Find("passed");
      if (n && ok && !passed.count(n->text())) passed[n->text()] = ok->text() == "true";
    }
  }
  for (const auto& a : p.assertions) {
    const auto it = passed.find(a);
    rec.assertions.push_back(it == passed.end() ? "" : it->second ? "pass" : "fail");
  }
  // A success: the mission ran to its end and every assertion of the rule passed.
  rec.success = r.exit_code != 4 && r.status == "complete";
  for (const auto& a : p.success) {
    const auto it = passed.find(a);
    rec.success = rec.success && it != passed.end() && it->second;
  }
  for (const auto& m : p.metrics) rec.metrics.push_back(MetricValue(m, s));
  if (const JsonValue* rtf = s.Find("rtf"); rtf && rtf->type() == JsonValue::Type::kNumber) rec.rtf = rtf->text();
  return rec;
}

std::string ResultsCsv(const Plan& p, const std::vector<RunRecord>& runs) {
  std::ostringstream o;
  o << "run,cell,seed";
  for (const auto& q : p.parameters) o << "," << CsvField(q.name);
  o << ",status,exit_code,success";
  for (const auto& a : p.assertions) o << "," << CsvField(a);
  for (const auto& m : p.metrics) o << "," << CsvField(m.name);
  o << ",wall_s,rtf\n";  // the machine's columns, last
  for (const auto& r : runs) {
    o << r.name << "," << r.cell << "," << r.seed;
    const auto v = p.CellValues(r.cell);
    for (std::size_t k = 0; k < p.parameters.size(); ++k) {
      o << "," << CsvField(p.parameters[k].values[static_cast<std::size_t>(v[k])]);
    }
    o << "," << r.result.status << "," << r.result.exit_code << "," << (r.success ? 1 : 0);
    for (const auto& a : r.assertions) o << "," << a;
    for (const auto& m : r.metrics) o << "," << m;
    char wall[32];
    std::snprintf(wall, sizeof wall, "%.3f", r.result.wall_s);
    o << "," << wall << "," << r.rtf << "\n";
  }
  return o.str();
}

std::string CampaignSummaryJson(const Plan& p, const std::vector<RunRecord>& runs) {
  Json j = Json::Object();
  j.Key("campaign").Str(p.name);
  j.Key("campaign_id").Str(p.id);
  j.Key("scenario").Str(fs::path(p.scenario_file).filename().string());
  j.Key("seeds_per_cell").Int(p.seeds);
  j.Key("runs_total").Int(p.runs());
  j.Key("runs_done").Int(static_cast<std::int64_t>(runs.size()));
  j.Key("complete").Bool(static_cast<int>(runs.size()) == p.runs());
  j.Key("success_needs").Raw(StringsJson(p.success));
  j.Key("parameters").Raw(ParametersJson(p.parameters));

  std::vector<const RunRecord*> all;
  std::map<int, std::vector<const RunRecord*>> by_cell;
  for (const auto& r : runs) {
    all.push_back(&r);
    by_cell[r.cell].push_back(&r);
  }
  {
    const Tally t = TallyOf(p, all);
    Json o = Json::Object();
    AddRate(o, t.successes, t.runs);
    o.Key("aborted").Int(t.aborted);
    j.Key("overall").Add(o);
  }
  Json cells = Json::Array();
  for (const auto& [cell, rs] : by_cell) {
    const Tally t = TallyOf(p, rs);
    Json c = Json::Object();
    c.Key("cell").Int(cell);
    Json vals = Json::Object();
    const auto v = p.CellValues(cell);
    for (std::size_t k = 0; k < p.parameters.size(); ++k) {
      vals.Key(p.parameters[k].name).Str(p.parameters[k].values[static_cast<std::size_t>(v[k])]);
    }
    c.Key("parameters").Add(vals);
    AddRate(c, t.successes, t.runs);
    c.Key("aborted").Int(t.aborted);
    Json as = Json::Object();
    for (std::size_t a = 0; a < p.assertions.size(); ++a) {
      Json x = Json::Object();
      AddRate(x, t.passed[a], t.runs);
      as.Key(p.assertions[a]).Add(x);
    }
    c.Key("assertions").Add(as);
    Json ms = Json::Object();
    for (std::size_t m = 0; m < p.metrics.size(); ++m) ms.Key(p.metrics[m].name).Add(MetricStats(t.metrics[m]));
    c.Key("metrics").Add(ms);
    cells.Add(c);
  }
  j.Key("cells").Add(cells);
  // Pooled over the other parameters: the success rate at each value of each parameter.
  Json by = Json::Object();
  for (std::size_t k = 0; k < p.parameters.size(); ++k) {
    Json list = Json::Array();
    for (std::size_t val = 0; val < p.parameters[k].values.size(); ++val) {
      std::vector<const RunRecord*> rs;
      for (const auto& r : runs) {
        if (static_cast<std::size_t>(p.CellValues(r.cell)[k]) == val) rs.push_back(&r);
      }
      const Tally t = TallyOf(p, rs);
      Json x = Json::Object();
      x.Key("value").Str(p.parameters[k].values[val]);
      AddRate(x, t.successes, t.runs);
      list.Add(x);
    }
    by.Key(p.parameters[k].name).Add(list);
  }
  j.Key("by_parameter").Add(by);
  return j.str() + "\n";
}

void WriteFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp + ": cannot write the file");
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(tmp + ": write failed (disk full?)");
  }
  fs::rename(tmp, path);
}

int Collect(const std::vector<std::string>& dirs, const std::string& out, std::ostream& err, bool quiet) {
  if (dirs.empty()) {
    err << "shoal sweep collect: give at least one sweep output directory\n";
    return 2;
  }
  Plan plan;
  std::string plan_file;
  try {
    for (const auto& d : dirs) {
      const std::string f = d + "/campaign.json";
      Plan q = ReadPlan(f);
      if (plan_file.empty()) {
        plan = q;
        plan_file = f;
      } else if (q.id != plan.id) {
        err << "shoal sweep collect: " << f << " is campaign '" << q.name << "' (id " << q.id << "), but " << plan_file
            << " is '" << plan.name << "' (id " << plan.id << "): shards of different campaigns (or of an edited one) do not merge\n";
        return 2;
      }
    }
  } catch (const ConfigError& e) {
    err << "shoal sweep collect: " << e.what() << "\n";
    return 2;
  }
  std::vector<RunRecord> runs;
  int missing = 0;
  std::string first_missing;
  try {
    for (int i = 0; i < plan.runs(); ++i) {
      bool found = false;
      for (const auto& d : dirs) {
        const std::string rd = d + "/runs/" + plan.RunName(i);
        RunStatus st;
        std::string other;
        if (!ReadResult(rd, plan, &st, &other)) {
          if (!other.empty()) {
            err << "shoal sweep collect: " << rd << "/result.json belongs to campaign id " << other << ", not " << plan.id
                << " (" << plan_file << ")\n";
            return 2;
          }
          continue;
        }
        runs.push_back(ReadRunRecord(plan, i, rd, st));
        found = true;
        break;
      }
      if (!found && missing++ == 0) first_missing = plan.RunName(i);
    }
  } catch (const ConfigError& e) {
    err << "shoal sweep collect: " << e.what() << "\n";
    return 2;
  }
  fs::create_directories(out + "/figures");
  WriteFileAtomic(out + "/results.csv", ResultsCsv(plan, runs));
  WriteFileAtomic(out + "/summary.json", CampaignSummaryJson(plan, runs));
  std::vector<std::string> figs;
  try {
    figs = WriteCampaignFigures(plan, runs, out + "/figures");
  } catch (const std::exception& e) {
    err << "shoal sweep: figures not written: " << e.what() << "\n";
  }
  if (!quiet) {
    long ok = 0;
    for (const auto& r : runs) ok += r.success;
    const auto [lo, hi] = WilsonInterval(ok, static_cast<long>(runs.size()));
    std::printf("%s: %zu of %d runs, %ld successes (%.1f %%, 95 %% CI %.1f-%.1f %%)\n", plan.name.c_str(), runs.size(),
                plan.runs(), ok, runs.empty() ? 0.0 : 100.0 * static_cast<double>(ok) / static_cast<double>(runs.size()),
                100.0 * lo, 100.0 * hi);
    std::printf("  %s/results.csv\n  %s/summary.json\n", out.c_str(), out.c_str());
    for (const auto& f : figs) std::printf("  %s/figures/%s\n", out.c_str(), f.c_str());
  }
  if (missing > 0) {
    err << "shoal sweep: " << missing << " of " << plan.runs() << " runs have no result yet (the first: " << first_missing
        << "); summary.json says \"complete\": false\n";
    return 4;
  }
  return 0;
}

}  // namespace shoal::sweep
