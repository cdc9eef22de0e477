#pragma once
// The command-line framework: every subcommand declares its options once; parsing, --help, and the
// one-line errors for unknown or missing flags come from here.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace rag6d::cli {

struct Option {
  std::string name;        // without the leading "--"
  std::string value_name;  // empty for a boolean flag
  std::string help;
  std::string default_value;  // shown in --help; empty means "no default"
  bool required = false;
};

// Thrown for a bad command line: main prints it with the usage hint and exits with status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  bool flag(const std::string& name) const { return has(name); }
  std::string get(const std::string& name) const;  // the value, or the option's default
  int get_int(const std::string& name) const;
  double get_double(const std::string& name) const;
  void set(const std::string& name, const std::string& value) { values_[name] = value; }
  void set_defaults(const std::vector<Option>& options);
  // The command's one positional argument (Command::positional); empty when not given.
  const std::string& positional() const { return positional_; }
  void set_positional(const std::string& value) { positional_ = value; }

 private:
  std::map<std::string, std::string> values_;
  std::string positional_;
};

struct Command {
  std::string name;
  std::string summary;
  std::vector<Option> options;
  int (*run)(const Args& args);
  std::string positional = "";  // the name of its one optional positional argument, if it takes one
};

// Parses argv (after the command name) against the command's options; throws UsageError.
Args parse(const Command& command, const std::vector<std::string>& argv);
std::string usage(const Command& command);

}  // namespace rag6d::cli
