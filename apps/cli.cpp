#include "apps/cli.h"

#include <cmath>
#include <sstream>

namespace rag6d::cli {

namespace {
const Option* find_option(const Command& command, const std::string& name) {
  for (const auto& o : command.options)
    if (o.name == name) return &o;
  return nullptr;
}
}  // namespace

std::string Args::get(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::string() : it->second;
}

int Args::get_int(const std::string& name) const {
  const std::string v = get(name);
  size_t used = 0;
  int result = 0;
  try {
    result = std::stoi(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != v.size()) throw UsageError("--" + name + " expects an integer, got '" + v + "'");
  return result;
}

double Args::get_double(const std::string& name) const {
  const std::string v = get(name);
  size_t used = 0;
  double result = 0;
  try {
    result = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != v.size() || !std::isfinite(result))
    throw UsageError("--" + name + " expects a finite number, got '" + v + "'");
  return result;
}

void Args::set_defaults(const std::vector<Option>& options) {
  for (const auto& o : options)
    if (!o.value_name.empty() && !o.default_value.empty() && !has(o.name)) values_[o.name] = o.default_value;
}

Args parse(const Command& command, const std::vector<std::string>& argv) {
  Args args;
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.rfind("--", 0) != 0) {
      if (command.positional.empty() || !args.positional().empty()) throw UsageError("unexpected argument '" + a + "'");
      args.set_positional(a);
      continue;
    }
    std::string name = a.substr(2), value;
    const size_t eq = name.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const Option* o = find_option(command, name);
    if (!o) throw UsageError("unknown option --" + name);
    if (o->value_name.empty()) {
      if (inline_value) throw UsageError("option --" + name + " takes no value");
      args.set(name, "1");
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= argv.size()) throw UsageError("option --" + name + " needs a value (" + o->value_name + ")");
      value = argv[++i];
    }
    args.set(name, value);
  }
  for (const auto& o : command.options)
    if (o.required && !args.has(o.name)) throw UsageError("missing required option --" + o.name);
  args.set_defaults(command.options);
  return args;
}

std::string usage(const Command& command) {
  std::ostringstream out;
  out << "usage: rag6d " << command.name;
  if (!command.positional.empty()) out << " [" << command.positional << "]";
  for (const auto& o : command.options)
    if (o.required) out << " --" << o.name << " " << o.value_name;
  out << " [options]\n\n" << command.summary << "\n\noptions:\n";
  for (const auto& o : command.options) {
    std::string left = "  --" + o.name + (o.value_name.empty() ? "" : " " + o.value_name);
    out << left << std::string(left.size() < 28 ? 28 - left.size() : 1, ' ') << o.help;
    if (o.required) out << " (required)";
    if (!o.default_value.empty()) out << " [default: " << o.default_value << "]";
    out << "\n";
  }
  return out.str();
}

}  // namespace rag6d::cli
