// SPDX-License-Identifier: MIT
/// @file The compiled module geotrack._geotrack: one bind_<stage> function per stage
/// (pycolmap's layout), called from one PYBIND11_MODULE.
#include "common.hpp"
#include "geotrack/app/progress.hpp"
#include "geotrack/core/memory.hpp"
#include "geotrack/version.hpp"

PYBIND11_MODULE(_geotrack, m) {
  namespace gp = geotrack::python;
  m.doc() = "geotrack's compiled core (use the geotrack package).";
  m.attr("__version__") = GEOTRACK_VERSION_STRING;
  // The commands run in-process print no summaries (results are returned); progress is per call.
  geotrack::app::global_options().quiet = true;
  // As the geotrack program: frame-sized buffers stay in the heap between frames (glibc mallopt;
  // a 4K registration otherwise spends a third of its CPU time in page faults).
  (void)geotrack::keep_frame_buffers_in_heap();
  gp::bind_core(m);
  gp::bind_registration(m);
  gp::bind_tracking(m);
  gp::bind_extract(m);
  gp::bind_georeference(m);
  gp::bind_metrics(m);
  gp::bind_synth(m);
  gp::bind_batch(m);
  gp::bind_layout(m);
  gp::bind_measures(m);
  // The public classes are geotrack.X (re-exported by the package), not geotrack._geotrack.X.
  for (const char* name : {"TrackTable",
                           "Registrar",
                           "BotSort",
                           "ByteTrack",
                           "Tracker",
                           "RegistrationConfig",
                           "TrackerConfig",
                           "BotSortOptions",
                           "OcSortOptions",
                           "FastTrackerOptions",
                           "TrackTrackOptions",
                           "SharedTrackerOptions",
                           "DetectionEvalConfig",
                           "DetectorKind",
                           "MatcherKind",
                           "EstimatorKind",
                           "OrbImpl",
                           "MatcherImpl",
                           "FilterKind",
                           "ModelKind",
                           "BoxFormat",
                           "TrackerKind",
                           "GmcMethod",
                           "DetectionSetFormat",
                           "PrTail"})
    m.attr(name).attr("__module__") = "geotrack";
}
