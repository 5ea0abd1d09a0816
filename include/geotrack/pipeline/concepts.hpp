// SPDX-License-Identifier: MIT
/// @file What the pipeline needs from its three policies: a `detection::ObjectDetector`, a
/// `tracking::Tracker` and a `registration::FrameRegistrar`; and how the tracker's camera-motion
/// input is fed from the frame (sparse optical flow), the frame index (external warps) or the
/// registration (RegistrarGmc: one registration serves tracking and stabilisation).
#pragma once

#include <concepts>
#include <type_traits>

#include <opencv2/core.hpp>

#include "geotrack/core/types.hpp"
#include "geotrack/detection/concepts.hpp"
#include "geotrack/registration/concepts.hpp"
#include "geotrack/tracking/concepts.hpp"
#include "geotrack/tracking/gmc.hpp"

namespace geotrack::pipeline {

/// The tracker policy (`tracking::BotSort<Gmc>`, `tracking::ByteTrack`).
template <class T>
concept TrackerPolicy = tracking::Tracker<T>;

/// The registrar policy (`registration::Registrar<F, M, R>`, `registration::AnyRegistrar`).
template <class T>
concept RegistrarPolicy = registration::FrameRegistrar<T>;

/// The tracker's camera-motion input kinds the pipeline can supply.
template <class T>
concept GmcFromImage = std::same_as<typename T::Input, cv::Mat>;
template <class T>
concept GmcFromFrameIndex = std::same_as<typename T::Input, FrameIndex>;
template <class T>
concept GmcFromRegistration = std::same_as<typename T::Input, Homography>;
template <class T>
concept GmcNone = std::same_as<typename T::Input, tracking::NoGmc::Input>;

/// True when the pipeline knows how to feed the tracker's `Input`.
template <class T>
concept FeedableTracker = TrackerPolicy<T> && (GmcFromImage<T> || GmcFromFrameIndex<T> ||
                                               GmcFromRegistration<T> || GmcNone<T>);

}  // namespace geotrack::pipeline
