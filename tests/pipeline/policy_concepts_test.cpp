// SPDX-License-Identifier: MIT
/// @file The shipped frame sources and sinks satisfy their concepts (the checks live here, not in the headers, so that
/// a translation unit that includes a header does not instantiate the policies it does not use).
#include "geotrack/pipeline.hpp"

static_assert(geotrack::pipeline::FrameSource<geotrack::pipeline::VideoFileSource>);
static_assert(geotrack::pipeline::FrameSource<geotrack::pipeline::MatSequenceSource>);
static_assert(geotrack::pipeline::FrameSinkWithStart<geotrack::pipeline::TableSink>);
static_assert(geotrack::pipeline::FrameSink<geotrack::pipeline::CallbackSink>);
