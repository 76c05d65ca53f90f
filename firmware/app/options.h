#pragma once
// Command line and configuration file of `brdf-sensor`. Every option can be given as a flag
// (--name VALUE or --name=VALUE; on/off options as bare --name) or as a line of the file named
// by --config ("name = value", '#' starts a comment); flags override the file. The table in
// options.cpp is the single source of names, defaults and help text.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace brdf::fw {

struct OptionSpec {
  const char* name;
  const char* default_value;  // nullptr: no default (required where used)
  const char* section;
  const char* help;
  bool is_switch = false;  // on/off, given without a value on the command line
};

class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& what) : std::runtime_error(what) {}
};

class Options {
 public:
  static const std::vector<OptionSpec>& specs();
  static std::string help_text();

  // Parses the command line and the --config file it names. Throws UsageError.
  void parse(int argc, char** argv);

  bool given(const std::string& name) const { return values_.count(name) != 0; }
  std::string text(const std::string& name) const;
  long long integer(const std::string& name, long long lo, long long hi) const;
  double real(const std::string& name, double lo, double hi) const;
  bool on(const std::string& name) const;

 private:
  void set(const std::string& name, const std::string& value, const std::string& where);
  const OptionSpec& spec(const std::string& name, const std::string& where) const;
  std::map<std::string, std::string> values_;
};

}  // namespace brdf::fw
