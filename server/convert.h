// The one place that converts between fringe.v1 protos and core types, and
// between core Status and grpc::Status. Service methods stay thin: they call
// these, the core, and the cache.
#pragma once

#include <grpcpp/support/status.h>

#include "fringe/base/status.h"
#include "fringe/phase_space/scene_wdf.h"
#include "fringe/planning/plan.h"
#include "fringe/render/render.h"
#include "fringe/render/sweep.h"
#include "fringe/v1/fringe.pb.h"
#include "wdf_cache.h"

namespace fringe::server {

// The scene of a request, validated field by field as SCENE.md defines it
// (defaults applied: plane wave, 550 nm, pixelsY 1, tolerance 0.01, ...).
// Errors: INVALID_ARGUMENT naming the field, e.g. "grating: exactly one kind
// is required"; UNIMPLEMENTED for a grating element.
StatusOr<SceneDesc> SceneFromProto(const v1::Scene& scene);

Method MethodFromProto(v1::Method method);
// INVALID_ARGUMENT naming axis.parameter for a value the enum lacks.
StatusOr<SweepAxis> SweepAxisFromProto(const v1::SweepAxis& axis);
v1::Method MethodToProto(Method method);

void DiagnosticsToProto(const RenderDiagnostics& d, v1::RenderMetadata* out);
void PlanToProto(const RenderPlan& plan, v1::RenderPlan* out);
// A ray plan's count, its measured miss and warnings (RenderRays' head).
void RayPlanToProto(const RayPlan& plan, v1::RenderMetadata* out);
void CacheStatsToProto(const CacheStatsSnapshot& s, v1::CacheStats* out);

grpc::Status ToGrpc(const Status& status);

}  // namespace fringe::server
