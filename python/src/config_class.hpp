// SPDX-License-Identifier: MIT
/// @file Binding the library's typed configurations as Python classes: `bind_enum` makes a C++
/// enum a Python enum that also accepts its name as a string (`detector="sift"`), and
/// `ConfigClass` makes a configuration struct a class whose attributes are the struct's fields
/// (with their docstrings), whose constructor takes the fields as keyword arguments, and whose
/// keyword options can be applied onto an existing object (`set_fields`): an unknown key is a
/// TypeError naming it and listing the fields, a value of the wrong type a TypeError naming the
/// field and the type expected.
#pragma once

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace geotrack::python {

namespace py = pybind11;

/// Binds enum `E` as `scope.name`, its members named by `to_string(E)` (the reference's names,
/// found by ADL), and lets a Python string convert to it implicitly: an unknown name is a
/// ValueError listing the valid ones.
template <class E>
py::enum_<E> bind_enum(py::handle scope, const char* name, std::initializer_list<E> values, const char* doc) {
  py::enum_<E> e(scope, name, doc);
  std::string valid;
  for (const E v : values) {
    const std::string n(to_string(v));
    std::string member = n;  // an attribute name: "exact-fast" is member exact_fast (the string stays valid)
    for (char& c : member)
      if (c == '-') c = '_';
    e.value(member.c_str(), v);
    valid += (valid.empty() ? "" : ", ") + n;
  }
  const std::vector<E> all(values);
  e.def(py::init([all, valid, type = std::string(name)](const std::string& s) {
          for (const E v : all)
            if (s == to_string(v)) return v;
          throw py::value_error(type + ": expected one of " + valid + ", got '" + s + "'");
        }),
        py::arg("name"));
  e.attr("__str__") = py::cpp_function([](E v) { return std::string(to_string(v)); }, py::is_method(e));
  py::implicitly_convertible<py::str, E>();
  return e;
}

/// A function argument of enum type `E` bound with bind_enum: an `E` or its name. @throws ValueError
/// for an unknown name (listing the valid ones), TypeError naming `arg` for another type.
template <class E>
E enum_argument(py::handle v, const char* arg) {
  if (py::isinstance<py::str>(v)) return py::type::of<E>()(v).template cast<E>();
  try {
    return v.cast<E>();
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(arg) + ": expected " + std::string(py::str(py::type::of<E>().attr("__name__"))) +
                         " or its name, got " + std::string(py::str(py::type::handle_of(v).attr("__name__"))));
  }
}

/// The Python class of configuration struct `T`. Declare each field with `field`; the
/// constructor `T(**fields)`, `set_fields`, `to_dict()`, `copy()`, `__repr__` and `__eq__` (by
/// to_dict) follow from the declarations.
template <class T>
class ConfigClass {
 public:
  ConfigClass(py::handle scope, const char* name, const char* doc)
      : name_(name), setters_(std::make_shared<Setters>()), cls_(scope, name, doc) {
    registry_slot() = setters_.get();
    auto setters = setters_;
    const std::string type = name_;
    cls_.def(py::init([setters, type](const py::kwargs& kwargs) {
      auto t = std::make_unique<T>();
      apply(*t, *setters, kwargs, type);
      return t;
    }));
    cls_.def(
        "set_fields", [setters, type](T& t, const py::kwargs& kwargs) { apply(t, *setters, kwargs, type); },
        "Sets the fields given as keyword arguments (unknown names and wrong types are TypeErrors).");
    cls_.def(
        "to_dict",
        [setters](const py::object& self) {
          py::dict d;
          for (const auto& n : setters->order) d[py::str(n)] = self.attr(n.c_str());
          return d;
        },
        "The fields as a dict (nested configurations stay objects).");
    cls_.def(
        "copy", [](const T& t) { return T(t); }, "An independent copy.");
    cls_.def("__copy__", [](const T& t) { return T(t); });
    cls_.def(
        "__deepcopy__", [](const T& t, const py::dict&) { return T(t); }, py::arg("memo"));
    cls_.def("__repr__", [setters, type](const py::object& self) {
      std::string s = type + "(";
      for (std::size_t i = 0; i < setters->order.size(); ++i)
        s += (i ? ", " : "") + setters->order[i] + "=" + std::string(py::repr(self.attr(setters->order[i].c_str())));
      return s + ")";
    });
    cls_.def("__eq__", [](const py::object& a, const py::object& b) {
      if (!py::isinstance(b, py::type::of(a))) return false;
      return a.attr("to_dict")().equal(b.attr("to_dict")());
    });
  }

  /// Declares field `member` as attribute `name` (read-write; docstring `doc`). A path field is a
  /// str attribute ('' = not given) that also takes an os.PathLike.
  template <class M>
  ConfigClass& field(const char* name, M T::*member, const char* doc) {
    const std::string field_name = name, type = name_;
    const std::string key = type + "." + field_name;
    setters_->order.push_back(field_name);
    if constexpr (std::is_same_v<M, std::filesystem::path>) {
      cls_.def_property(
          name, [member](const T& t) { return (t.*member).string(); },
          [member, key](T& t, const py::object& v) { t.*member = path_value(v, key); }, doc);
      setters_->set[field_name] = [member, key](T& t, py::handle v) { t.*member = path_value(v, key); };
      return *this;
    } else {
      cls_.def_readwrite(name, member, doc);
      setters_->set[field_name] = [member, key](T& t, py::handle v) {
        try {
          t.*member = v.cast<M>();
        } catch (const py::cast_error&) {
          using E = typename optional_value<M>::type;
          if constexpr (std::is_enum_v<E>)  // an unknown name: the enum's ValueError lists the valid ones
            if (py::isinstance<py::str>(v)) {
              try {
                py::type::of<E>()(v);
              } catch (const py::error_already_set& e) {
                if (!e.matches(PyExc_ValueError)) throw;
                throw py::value_error(key + ": " + std::string(py::str(e.value())));
              }
            }
          throw py::type_error(key + ": expected " + expected_type<M>() + ", got " +
                               std::string(py::str(py::type::handle_of(v).attr("__name__"))) + " " + short_repr(v));
        }
      };
      return *this;
    }
  }

  /// The names of the declared fields, in declaration order (empty before the class is bound).
  static std::vector<std::string> field_names() {
    const auto* s = registry();
    return s == nullptr ? std::vector<std::string>{} : s->order;
  }

  /// Whether `name` is a declared field.
  static bool has_field(const std::string& name) {
    const auto* s = registry();
    return s != nullptr && s->set.count(name) > 0;
  }

  /// The pybind11 class, for methods of its own.
  py::class_<T>& cls() { return cls_; }

  /// Applies keyword options onto `t` through the fields of `T`'s bound class (for functions that
  /// take a configuration and keyword overrides of its fields). `function` names the caller in
  /// errors. @throws TypeError for an unknown key or a value of the wrong type.
  static void set_fields(T& t, const py::kwargs& kwargs, const std::string& function) {
    const auto* s = registry();
    if (s == nullptr) throw std::logic_error("ConfigClass: the class is not bound");
    apply(t, *s, kwargs, function);
  }

 private:
  struct Setters {
    std::vector<std::string> order;
    std::map<std::string, std::function<void(T&, py::handle)>> set;
  };

  /// The value type of an optional field (`M` itself otherwise).
  template <class M>
  struct optional_value {
    using type = M;
  };
  template <class M>
  struct optional_value<std::optional<M>> {
    using type = M;
  };

  /// The Python type a field takes, for errors ("float", "GeoTier or None").
  template <class M>
  static std::string expected_type() {
    if constexpr (!std::is_same_v<typename optional_value<M>::type, M>)
      return expected_type<typename optional_value<M>::type>() + " or None";
    else
      return py::str(py::type::handle_of(py::cast(M{})).attr("__name__"));
  }

  /// repr(v), shortened to 60 characters.
  static std::string short_repr(py::handle v) {
    std::string r = py::repr(v);
    if (r.size() > 60) r = r.substr(0, 57) + "...";
    return "(" + r + ")";
  }

  /// The text of a str or os.PathLike value of field `key`. @throws TypeError for anything else.
  static std::filesystem::path path_value(py::handle v, const std::string& key) {
    if (py::isinstance<py::str>(v)) return v.cast<std::string>();
    if (py::hasattr(v, "__fspath__")) {
      const py::object p = py::module_::import("os").attr("fspath")(v);
      if (py::isinstance<py::str>(p)) return p.cast<std::string>();
    }
    throw py::type_error(key + ": expected str or os.PathLike, got " +
                         std::string(py::str(py::type::handle_of(v).attr("__name__"))) + " " + short_repr(v));
  }

  static const Setters*& registry_slot() {
    static const Setters* s = nullptr;
    return s;
  }
  static const Setters* registry() { return registry_slot(); }

  static void apply(T& t, const Setters& s, const py::kwargs& kwargs, const std::string& who) {
    for (const auto& [key, value] : kwargs) {
      const std::string k = py::str(key);
      const auto it = s.set.find(k);
      if (it == s.set.end()) {
        std::string valid;
        for (const auto& n : s.order) valid += (valid.empty() ? "" : ", ") + n;
        throw py::type_error(who + "() got an unexpected keyword argument '" + k + "' (fields: " + valid + ")");
      }
      it->second(t, value);
    }
  }

  std::string name_;
  std::shared_ptr<Setters> setters_;  // owned by the class's methods too, so it lives as long as the module
  py::class_<T> cls_;
};

}  // namespace geotrack::python
