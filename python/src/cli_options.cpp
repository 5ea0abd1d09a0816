// SPDX-License-Identifier: MIT
/// @file Python keyword options as command-line options (common.hpp): the remaining use of CLI11
/// in the module, for the commands it still runs through the program's declarations.
#include <CLI/CLI.hpp>

#include <algorithm>

#include "common.hpp"

namespace geotrack::python {

std::vector<std::string> option_tokens(const CLI::App& app, const py::dict& kwargs, const std::string& function) {
  std::vector<std::string> args;
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    std::string flag = "--" + name;
    for (char& c : flag)
      if (c == '_') c = '-';
    const CLI::Option* o = app.get_option_no_throw(flag);
    if (o == nullptr || name.find('-') != std::string::npos) {
      std::string valid;
      for (const CLI::Option* x : app.get_options()) {
        std::string n = x->get_name(false, true);
        if (n.rfind("--", 0) != 0 || n == "--help") continue;
        n = n.substr(2);
        for (char& c : n)
          if (c == '-') c = '_';
        valid += (valid.empty() ? "" : ", ") + n;
      }
      throw py::type_error(function + "() got an unexpected keyword argument '" + name + "' (options: " + valid + ")");
    }
    if (value.is_none()) continue;
    if (o->get_expected_max() == 0) {  // a flag (takes no value)
      if (!py::isinstance<py::bool_>(value))
        throw py::type_error(function + "(): " + name + " is a flag: expected True or False, got " + type_name(value));
      if (value.cast<bool>()) args.push_back(flag);
      continue;
    }
    if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
      args.push_back(flag);
      for (const auto& e : value) args.push_back(option_text(e));
    } else {
      args.push_back(flag + "=" + option_text(value));  // '=' keeps a negative number a value
    }
  }
  return args;
}

py::list option_table(const CLI::App& app, const std::vector<std::string>& skip) {
  py::list out;
  for (const CLI::Option* o : app.get_options()) {
    std::string n = o->get_name(false, true);
    if (n.rfind("--", 0) != 0 || n == "--help") continue;
    n = n.substr(2);
    for (char& c : n)
      if (c == '-') c = '_';
    if (std::find(skip.begin(), skip.end(), n) != skip.end()) continue;
    out.append(py::make_tuple(n, o->get_description()));
  }
  return out;
}

void parse_options(CLI::App& app, const py::dict& kwargs, const std::string& function) {
  std::vector<std::string> args = option_tokens(app, kwargs, function);
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    throw py::value_error(function + "(): " + e.what());
  }
}

}  // namespace geotrack::python
