// SPDX-License-Identifier: MIT
/// @file Checkpoints of the trackers that list their state once: one `visit_state(v, self)`
/// per tracker names every option and member that survives a frame, and the same list writes
/// (StateWriter) and reads back (StateReader) the state, so the two can never drift apart.
/// Options are written too and must match on reading (a checkpoint of a tracker with other
/// options is refused, naming the option). BasicTracker (BoT-SORT, ByteTrack) keeps its own
/// hand-written layout (tracker.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "geotrack/core/archive.hpp"
#include "geotrack/core/error.hpp"

namespace geotrack::tracking::detail {

template <class T>
concept FixedMatrix = requires(T m) {
  T::SizeAtCompileTime;
  m.data();
}
&&(T::SizeAtCompileTime > 0);

template <class T>
concept ArchivedPair = requires(T p) {
  p.first;
  p.second;
};

template <class T>
concept FixedArray = requires {
  std::tuple_size<T>::value;
}
&&!ArchivedPair<T>;

template <class T>
concept Sequence = requires(T s) {
  typename T::value_type;
  s.size();
  s.resize(0);
  s.begin();
}
&&!FixedMatrix<T>;

/// Writes the fields a tracker's `visit_state` names, in that order.
class StateWriter {
 public:
  explicit StateWriter(ArchiveWriter& a) : a_(a) {}
  /// One member.
  template <class T>
  void operator()(const T& v, std::string_view /*name*/) {
    put(v);
  }
  /// One option (checked on reading).
  template <class T>
  void option(const T& v, std::string_view name) {
    (*this)(v, name);
  }
  /// A sequence of structs, each written by `each(element)`.
  template <class S, class F>
  void items(const S& s, std::string_view /*name*/, F&& each) {
    a_.put<std::uint64_t>(s.size());
    for (const auto& e : s) each(e);
  }

 private:
  template <class T>
  void put(const T& v) {
    if constexpr (std::is_same_v<T, bool>)
      a_.put_bool(v);
    else if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>)
      a_.put(v);
    else if constexpr (FixedMatrix<T>)
      for (long i = 0; i < T::SizeAtCompileTime; ++i) a_.put(v.data()[i]);
    else if constexpr (ArchivedPair<T>)
      put(v.first), put(v.second);
    else if constexpr (FixedArray<T>)
      for (const auto& e : v) put(e);
    else if constexpr (Sequence<T>) {
      a_.put<std::uint64_t>(v.size());
      for (const auto& e : v) put(e);
    } else
      static_assert(sizeof(T) == 0, "StateWriter: a type without an archive layout");
  }
  ArchiveWriter& a_;
};

/// Reads what StateWriter wrote, through the same `visit_state`.
/// @throws Error (the archive's label, the field) when the bytes run out, a length is
/// implausible, or an option differs from this tracker's.
class StateReader {
 public:
  explicit StateReader(ArchiveReader& a) : a_(a) {}
  template <class T>
  void operator()(T& v, std::string_view name) {
    get(v, name);
  }
  template <class T>
  void option(const T& mine, std::string_view name) {
    T theirs{};
    get(theirs, name);
    if (!(theirs == mine))
      throw a_.fail(name,
                    "the checkpoint was written by a tracker with other options (this one has " + text(mine) + ")",
                    text(theirs));
  }
  template <class S, class F>
  void items(S& s, std::string_view name, F&& each) {
    s.resize(count(name));
    for (auto& e : s) each(e);
  }

 private:
  template <class T>
  static std::string text(const T& v) {
    if constexpr (std::is_same_v<T, bool>)
      return v ? "true" : "false";
    else if constexpr (std::is_enum_v<T>)
      return std::to_string(static_cast<long long>(v));
    else
      return std::to_string(v);
  }
  /// A length, at most one element per remaining byte (a corrupt length cannot allocate).
  std::size_t count(std::string_view name) {
    const auto n = a_.get<std::uint64_t>(name);
    if (n > a_.remaining())
      throw a_.fail(name, "length larger than the rest of the archive (corrupt checkpoint)", std::to_string(n));
    return static_cast<std::size_t>(n);
  }
  template <class T>
  void get(T& v, std::string_view name) {
    if constexpr (std::is_same_v<T, bool>)
      v = a_.get_bool(name);
    else if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>)
      v = a_.get<T>(name);
    else if constexpr (FixedMatrix<T>)
      for (long i = 0; i < T::SizeAtCompileTime; ++i) v.data()[i] = a_.get<typename T::Scalar>(name);
    else if constexpr (ArchivedPair<T>)
      get(v.first, name), get(v.second, name);
    else if constexpr (FixedArray<T>)
      for (auto& e : v) get(e, name);
    else if constexpr (Sequence<T>) {
      v.resize(count(name));
      for (auto& e : v) get(e, name);
    } else
      static_assert(sizeof(T) == 0, "StateReader: a type without an archive layout");
  }
  ArchiveReader& a_;
};

/// save_state / load_state for a tracker `Derived` that defines `static constexpr std::string_view
/// kStateName` (the archive section), `kStateVersion` (its layout), a static `visit_state(v, self)`,
/// `reset()` and a `gmc_` member, and befriends this class. The GMC policy's own state follows the
/// visited fields when the policy has one (SparseOptFlowGmc: the previous frame).
template <class Derived>
class CheckpointedState {
 public:
  /// Checkpoints: writes the whole state (every option, the counters, every track with its filter
  /// and history, the GMC policy's state) so that load_state on a tracker with the same options
  /// continues exactly as this one would.
  void save_state(ArchiveWriter& a) const {
    const Derived& self = static_cast<const Derived&>(*this);
    a.section(Derived::kStateName);
    a.put<std::uint32_t>(Derived::kStateVersion);
    StateWriter w(a);
    Derived::visit_state(w, self);
    if constexpr (requires { self.gmc_.save_state(a); }) self.gmc_.save_state(a);
    a.section("tracker end");
  }
  /// Restores what save_state wrote. @throws Error when the archive is truncated, holds another
  /// tracker's state or another layout, or was written with other options (naming the option);
  /// the tracker is then reset.
  void load_state(ArchiveReader& a) {
    Derived& self = static_cast<Derived&>(*this);
    self.reset();
    try {
      a.section(Derived::kStateName);
      if (const auto v = a.get<std::uint32_t>("tracker.version"); v != Derived::kStateVersion)
        throw a.fail("tracker.version", "unknown tracker state layout", std::to_string(v));
      StateReader r(a);
      Derived::visit_state(r, self);
      if constexpr (requires { self.gmc_.load_state(a); }) self.gmc_.load_state(a);
      a.section("tracker end");
    } catch (...) {
      self.reset();
      throw;
    }
  }
};

}  // namespace geotrack::tracking::detail
