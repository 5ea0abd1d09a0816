// SPDX-License-Identifier: MIT
/// @file AnyRegistrar: a type-erased FrameRegistrar (for the command line and the campaign; the
/// registrar a runtime configuration names is built by `make_registrar`, make_registrar.hpp). The
/// templated `Registrar<F, M, R>` stays the primary API; this wrapper costs one virtual call per
/// frame.
#pragma once

#include <memory>
#include <span>
#include <utility>

#include "geotrack/registration/concepts.hpp"
#include "geotrack/registration/options.hpp"
#include "geotrack/registration/reference_frame.hpp"
#include "geotrack/registration/registrar.hpp"

namespace geotrack::registration {

/// What AnyRegistrar needs from a wrapped type: a FrameRegistrar with Registrar's extra members.
template <class T>
concept WrappableRegistrar = FrameRegistrar<T> &&
    requires(T& r, const T& cr, const cv::Mat& f, std::span<const Box> b, RegistrationTrace* t, SharedReference ref,
             const FrameFeatures& ff) {
  { r.set_reference(f, b) } -> std::same_as<RegistrationReport>;
  { r.detect_frame(f, b) } -> std::same_as<FrameFeatures>;
  { r.register_features(ff, t) } -> std::same_as<RegistrationReport>;
  r.set_reference(ref);
  { cr.reference() } -> std::convertible_to<SharedReference>;
  { r.register_frame(f, b, t) } -> std::same_as<RegistrationReport>;
  r.reset_history();
  { cr.options() } -> std::convertible_to<const RegistrarOptions&>;
};

/// Holds any Registrar<F, M, R> (or another type with the same members) behind one interface.
/// Move-only. Thread safety: as the wrapped registrar (one per thread).
class AnyRegistrar {
 public:
  /// Wraps a registrar by value.
  template <class T>
  requires(WrappableRegistrar<T> &&
           !std::same_as<std::remove_cvref_t<T>, AnyRegistrar>) explicit AnyRegistrar(T registrar)
      : self_(std::make_unique<Model<T>>(std::move(registrar))) {}

  RegistrationReport set_reference(const cv::Mat& frame, std::span<const Box> boxes) {
    return self_->set_reference(frame, boxes);
  }
  void set_reference(SharedReference ref) { self_->adopt(std::move(ref)); }
  [[nodiscard]] SharedReference reference() const { return self_->reference(); }
  RegistrationReport register_frame(const cv::Mat& frame, std::span<const Box> boxes,
                                    RegistrationTrace* trace = nullptr) {
    return self_->register_frame(frame, boxes, trace);
  }
  /// See Registrar::detect_frame / register_features.
  [[nodiscard]] FrameFeatures detect_frame(const cv::Mat& frame, std::span<const Box> boxes) {
    return self_->detect_frame(frame, boxes);
  }
  RegistrationReport register_features(const FrameFeatures& cur, RegistrationTrace* trace = nullptr) {
    return self_->register_features(cur, trace);
  }
  void reset_history() { self_->reset_history(); }
  [[nodiscard]] const RegistrarOptions& options() const { return self_->options(); }
  /// The failure policy's state and its restoration (checkpoints; see Registrar).
  [[nodiscard]] FailurePolicy failure_policy() const { return self_->failure_policy(); }
  void set_failure_policy(const FailurePolicy& f) { self_->set_failure_policy(f); }

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual RegistrationReport set_reference(const cv::Mat&, std::span<const Box>) = 0;
    virtual void adopt(SharedReference) = 0;
    virtual SharedReference reference() const = 0;
    virtual RegistrationReport register_frame(const cv::Mat&, std::span<const Box>, RegistrationTrace*) = 0;
    virtual FrameFeatures detect_frame(const cv::Mat&, std::span<const Box>) = 0;
    virtual RegistrationReport register_features(const FrameFeatures&, RegistrationTrace*) = 0;
    virtual void reset_history() = 0;
    virtual const RegistrarOptions& options() const = 0;
    virtual FailurePolicy failure_policy() const = 0;
    virtual void set_failure_policy(const FailurePolicy&) = 0;
  };
  template <class T>
  struct Model final : Concept {
    explicit Model(T r) : r_(std::move(r)) {}
    RegistrationReport set_reference(const cv::Mat& f, std::span<const Box> b) override {
      return r_.set_reference(f, b);
    }
    void adopt(SharedReference ref) override { r_.set_reference(std::move(ref)); }
    SharedReference reference() const override { return r_.reference(); }
    RegistrationReport register_frame(const cv::Mat& f, std::span<const Box> b, RegistrationTrace* t) override {
      return r_.register_frame(f, b, t);
    }
    FrameFeatures detect_frame(const cv::Mat& f, std::span<const Box> b) override { return r_.detect_frame(f, b); }
    RegistrationReport register_features(const FrameFeatures& ff, RegistrationTrace* t) override {
      return r_.register_features(ff, t);
    }
    void reset_history() override { r_.reset_history(); }
    const RegistrarOptions& options() const override { return r_.options(); }
    FailurePolicy failure_policy() const override {
      if constexpr (requires(const T& r) { r.failure_policy(); })
        return r_.failure_policy();
      else
        throw make_error({"", 0, "registrar"},
                         "this registrar type does not expose its failure policy (checkpoints need one)");
    }
    void set_failure_policy(const FailurePolicy& f) override {
      if constexpr (requires(T & r) { r.set_failure_policy(f); })
        r_.set_failure_policy(f);
      else
        throw make_error({"", 0, "registrar"},
                         "this registrar type does not expose its failure policy (checkpoints need one)");
    }
    T r_;
  };
  std::unique_ptr<Concept> self_;
};

}  // namespace geotrack::registration
