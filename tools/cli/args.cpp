#include "tools/cli/args.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace oanet::cli {

ArgParser::ArgParser(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

ArgParser& ArgParser::option(const std::string& name, const std::string& default_value,
                             const std::string& help) {
  option_order_.push_back(name);
  options_[name] = Option{default_value, help, false};
  return *this;
}

ArgParser& ArgParser::flag(const std::string& name, const std::string& help) {
  option_order_.push_back(name);
  options_[name] = Option{"", help, true};
  return *this;
}

ArgParser& ArgParser::positional(const std::string& name, const std::string& help) {
  positionals_.emplace_back(name, help);
  return *this;
}

bool ArgParser::parse(const std::vector<std::string>& args) {
  std::size_t next_positional = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(help().c_str(), stdout);
      return false;
    }
    if (a.rfind("--", 0) == 0) {
      std::string name = a.substr(2), value;
      bool has_value = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_value = true;
      }
      auto it = options_.find(name);
      if (it == options_.end())
        throw UsageError("oanet " + command_ + ": unknown option --" + name + " (see --help)");
      if (it->second.is_flag) {
        if (has_value) throw UsageError("oanet " + command_ + ": --" + name + " takes no value");
        values_[name] = "1";
        continue;
      }
      if (!has_value) {
        if (i + 1 >= args.size())
          throw UsageError("oanet " + command_ + ": --" + name + " needs a value");
        value = args[++i];
      }
      values_[name] = value;
      continue;
    }
    if (next_positional >= positionals_.size())
      throw UsageError("oanet " + command_ + ": unexpected argument '" + a + "' (see --help)");
    values_[positionals_[next_positional++].first] = a;
  }
  if (next_positional < positionals_.size())
    throw UsageError("oanet " + command_ + ": missing " + positionals_[next_positional].first +
                     " (see --help)");
  return true;
}

std::string ArgParser::get(const std::string& name) const {
  if (auto it = values_.find(name); it != values_.end()) return it->second;
  auto opt = options_.find(name);
  if (opt == options_.end()) throw std::logic_error("undeclared option --" + name);
  return opt->second.default_value;
}

namespace {
template <class T, class F>
T convert(const std::string& command, const std::string& name, const std::string& text, F f) {
  try {
    std::size_t used = 0;
    T v = f(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  throw UsageError("oanet " + command + ": --" + name + " expects a number, got '" + text + "'");
}
}  // namespace

int ArgParser::get_int(const std::string& name) const {
  return convert<int>(command_, name, get(name),
                      [](const std::string& s, std::size_t* p) { return std::stoi(s, p); });
}

long long ArgParser::get_int64(const std::string& name) const {
  return convert<long long>(command_, name, get(name),
                            [](const std::string& s, std::size_t* p) { return std::stoll(s, p); });
}

double ArgParser::get_double(const std::string& name) const {
  return convert<double>(command_, name, get(name),
                         [](const std::string& s, std::size_t* p) { return std::stod(s, p); });
}

bool ArgParser::get_flag(const std::string& name) const { return values_.count(name) > 0; }

std::string ArgParser::get_choice(const std::string& name,
                                  const std::vector<std::string>& choices) const {
  std::string v = get(name);
  for (const auto& c : choices)
    if (c == v) return v;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
  throw UsageError("oanet " + command_ + ": --" + name + " must be one of " + list + ", got '" +
                   v + "'");
}

std::string ArgParser::help() const {
  std::ostringstream out;
  out << "usage: oanet " << command_;
  for (const auto& [name, h] : positionals_) out << " " << name;
  if (!options_.empty()) out << " [options]";
  out << "\n\n" << summary_ << "\n";
  if (!positionals_.empty()) {
    out << "\narguments:\n";
    for (const auto& [name, h] : positionals_) out << "  " << name << "\n      " << h << "\n";
  }
  if (!options_.empty()) {
    out << "\noptions:\n";
    for (const auto& name : option_order_) {
      const Option& o = options_.at(name);
      out << "  --" << name;
      if (!o.is_flag) out << " VALUE (default: " << (o.default_value.empty() ? "\"\"" : o.default_value) << ")";
      out << "\n      " << o.help << "\n";
    }
  }
  out << "  --help\n      show this help and exit\n";
  return out.str();
}

}  // namespace oanet::cli
