// SPDX-License-Identifier: MIT
/// @file The shipped registrars and OpenCV's robust fitter satisfy their concepts (the checks live here, not in the
/// headers, so that a translation unit that includes a header does not instantiate the policies it does not use).
#include "geotrack/registration.hpp"
#include "geotrack/robust/opencv_fitter.hpp"

static_assert(geotrack::robust::RobustFitter<geotrack::robust::OpenCvFitter>);
static_assert(geotrack::registration::FrameRegistrar<geotrack::registration::AnyRegistrar>);
static_assert(geotrack::registration::FrameRegistrar<geotrack::registration::PaperRegistrar>);
static_assert(geotrack::registration::SharedReferenceRegistrar<geotrack::registration::PaperRegistrar>);
static_assert(geotrack::registration::SharedReferenceRegistrar<geotrack::registration::FastRegistrar>);
