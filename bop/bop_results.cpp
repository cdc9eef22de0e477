#include "bop/bop_results.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include "bop/json_file.h"
#include "core/input_file.h"

namespace rag6d::bop {

namespace {

const char* const kHeader = "scene_id,im_id,obj_id,score,R,t,time";
// The toolkit rejects per-image times that differ by more than this (seconds).
constexpr double kTimeTolerance = 0.001;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!s.empty() && s.back() == sep) parts.emplace_back();
  return parts;
}

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// One row being parsed: every error names the file, the line and the field.
struct Row {
  const std::string& path;
  int line;

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
  }
  double number(const std::string& text, const char* field) const {
    const std::string t = trim(text);
    double v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v))
      fail(std::string("field ") + field + ": expected a number, got '" + t + "'");
    return v;
  }
  int integer(const std::string& text, const char* field) const {
    const std::string t = trim(text);
    int v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size() || v < 0)
      fail(std::string("field ") + field + ": expected a non-negative integer, got '" + t + "'");
    return v;
  }
  std::vector<double> numbers(const std::string& text, size_t count, const char* field) const {
    std::vector<double> out;
    std::istringstream in(text);
    std::string token;
    while (in >> token) out.push_back(number(token, field));
    if (out.size() != count)
      fail(std::string("field ") + field + ": expected " + std::to_string(count) + " space-separated numbers, got " +
           std::to_string(out.size()));
    return out;
  }
};

PoseEstimate parse_row(const Row& row, const std::string& text) {
  const std::vector<std::string> f = split(text, ',');
  if (f.size() != 7)
    row.fail("expected 7 comma-separated fields (" + std::string(kHeader) + "), got " + std::to_string(f.size()));
  PoseEstimate e;
  e.scene_id = row.integer(f[0], "scene_id");
  e.im_id = row.integer(f[1], "im_id");
  e.obj_id = row.integer(f[2], "obj_id");
  e.score = row.number(f[3], "score");
  const std::vector<double> R = row.numbers(f[4], 9, "R"), t = row.numbers(f[5], 3, "t");
  e.pose.R << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
  e.pose.t = Eigen::Vector3d(t[0], t[1], t[2]);
  e.time = row.number(f[6], "time");
  return e;
}

std::string format_number(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);  // shortest exact representation
  return std::string(buf, end);
}

// What read_results checks of each estimate, one after another; positions are lines of a file or
// indices of estimates given in memory, named by `unit`.
class EstimateChecker {
 public:
  EstimateChecker(const ResultsCheck& check, std::string unit) : check_(check), unit_(std::move(unit)) {}

  // Why the estimate at `position` is refused; "" when it is fine.
  std::string fault(const PoseEstimate& e, int position) {
    if (!check_.obj_ids.empty() && !check_.obj_ids.count(e.obj_id))
      return "obj_id " + std::to_string(e.obj_id) + " is not an object of the dataset";
    if (check_.has_image && !check_.has_image(e.scene_id, e.im_id))
      return "scene " + std::to_string(e.scene_id) + " image " + std::to_string(e.im_id) +
             " is not in the dataset split";
    const auto key = std::make_pair(e.scene_id, e.im_id);
    const auto it = image_time_.find(key);
    if (it == image_time_.end()) {
      image_time_[key] = {e.time, position};
    } else if (std::abs(it->second.first - e.time) > kTimeTolerance) {
      return "time " + format_number(e.time) + " differs from the time " + format_number(it->second.first) + " on " +
             unit_ + " " + std::to_string(it->second.second) + " for the same image (scene " +
             std::to_string(e.scene_id) + ", image " + std::to_string(e.im_id) + "); the time is per image";
    }
    return "";
  }

 private:
  const ResultsCheck& check_;
  std::string unit_;
  std::map<std::pair<int, int>, std::pair<double, int>> image_time_;  // (scene, im) -> (time, first position)
};

}  // namespace

std::vector<PoseEstimate> read_results(const std::string& path, const ResultsCheck& check) {
  std::istringstream in(read_input_file(path));
  std::string text;
  int line = 0;
  if (!std::getline(in, text))
    throw std::runtime_error(path + ":1: the file is empty (expected the header " + kHeader + ")");
  ++line;
  if (trim(text) != kHeader)
    throw std::runtime_error(path + ":1: expected the header '" + std::string(kHeader) + "', got '" + trim(text) + "'");

  std::vector<PoseEstimate> out;
  EstimateChecker checker(check, "line");
  while (std::getline(in, text)) {
    ++line;
    if (trim(text).empty()) continue;
    const Row row{path, line};
    PoseEstimate e = parse_row(row, text);
    const std::string fault = checker.fault(e, line);
    if (!fault.empty()) row.fail(fault);
    out.push_back(e);
  }
  return out;
}

void check_estimates(const std::vector<PoseEstimate>& estimates, const ResultsCheck& check, const std::string& source) {
  EstimateChecker checker(check, "estimate");
  for (size_t i = 0; i < estimates.size(); ++i) {
    const PoseEstimate& e = estimates[i];
    if (!std::isfinite(e.score) || !e.pose.R.allFinite() || !e.pose.t.allFinite())
      throw std::runtime_error(source + ": estimate " + std::to_string(i) + ": score, R and t must be finite");
    const std::string fault = checker.fault(e, static_cast<int>(i));
    if (!fault.empty()) throw std::runtime_error(source + ": estimate " + std::to_string(i) + ": " + fault);
  }
}

void write_results(const std::string& path, const std::vector<PoseEstimate>& estimates) {
  std::map<std::pair<int, int>, double> image_time;
  std::ostringstream out;
  out << kHeader << "\n";
  for (const PoseEstimate& e : estimates) {
    const auto [it, inserted] = image_time.emplace(std::make_pair(e.scene_id, e.im_id), e.time);
    if (!inserted && it->second != e.time)
      throw std::runtime_error(path + ": estimates of scene " + std::to_string(e.scene_id) + " image " +
                               std::to_string(e.im_id) + " have different times (" + format_number(it->second) + ", " +
                               format_number(e.time) + "); BOP results have one time per image");
    out << e.scene_id << "," << e.im_id << "," << e.obj_id << "," << format_number(e.score) << ",";
    for (int i = 0; i < 9; ++i) out << (i ? " " : "") << format_number(e.pose.R(i / 3, i % 3));
    out << ",";
    for (int i = 0; i < 3; ++i) out << (i ? " " : "") << format_number(e.pose.t(i));
    out << "," << format_number(e.time) << "\n";
  }
  write_text_file_atomic(path, out.str());
}

double average_time_per_image(const std::vector<PoseEstimate>& estimates) {
  std::map<std::pair<int, int>, bool> seen;
  std::vector<double> times;
  for (const PoseEstimate& e : estimates) {
    if (e.time < 0) return -1;
    if (seen.emplace(std::make_pair(e.scene_id, e.im_id), true).second) times.push_back(e.time);
  }
  if (times.empty()) return -1;
  double sum = 0;
  for (double t : times) sum += t;
  return sum / static_cast<double>(times.size());
}

ResultsName parse_results_filename(const std::string& path) {
  const std::string stem = std::filesystem::path(path).stem().string();
  const std::vector<std::string> parts = split(stem, '_');
  const auto bad = [&](const std::string& why) {
    return std::runtime_error(path + ": the results file name must be METHOD_DATASET-SPLIT.csv (" + why + ")");
  };
  if (parts.size() < 2 || parts[0].empty()) throw bad("no METHOD_ prefix");
  const std::vector<std::string> ds = split(parts[1], '-');
  if (ds.size() < 2 || ds[0].empty() || ds[1].empty()) throw bad("'" + parts[1] + "' is not DATASET-SPLIT");
  return {parts[0], ds[0], ds[1], ds.size() > 2 ? ds[2] : ""};
}

std::string results_filename(const std::string& method, const std::string& dataset, const std::string& split_name) {
  if (method.empty() || method.find('_') != std::string::npos)
    throw std::invalid_argument("results_filename: the method name '" + method + "' must be non-empty and have no '_'");
  for (const std::string& part : {dataset, split_name})
    if (part.empty() || part.find('_') != std::string::npos || part.find('-') != std::string::npos)
      throw std::invalid_argument("results_filename: '" + part + "' must be non-empty and have no '_' or '-'");
  return method + "_" + dataset + "-" + split_name + ".csv";
}

}  // namespace rag6d::bop
