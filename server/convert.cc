#include "convert.h"

#include <algorithm>
#include <string>
#include <utility>

#include "image_file.h"

namespace fringe::server {
namespace {

Orientation OrientationOf(v1::Orientation o) {
  switch (o) {
    case v1::Y:
      return Orientation::kY;
    case v1::XY:
      return Orientation::kXY;
    default:
      return Orientation::kX;
  }
}

// A mask's value per pixel, 0..1, row 0 at the top: a grey PNG's grey; an
// RGB one's Rec. 709 luma of the stored values (no transfer function: 0..255
// maps linearly, as SCENE.md's phase does). Alpha is ignored.
StatusOr<std::vector<float>> Grey(const std::string& bytes, const std::string& field, int* width,
                                  int* height) {
  FRINGE_ASSIGN_OR_RETURN(const Image img, DecodeImage(bytes, field));
  if (*width != 0 && (img.width != *width || img.height != *height)) {
    return InvalidArgumentError(field + " is " + std::to_string(img.width) + "x" +
                                std::to_string(img.height) + ", the amplitude image " +
                                std::to_string(*width) + "x" + std::to_string(*height) +
                                ": they must match");
  }
  *width = img.width;
  *height = img.height;
  const bool colour = img.channel_count() >= 3;
  std::vector<float> out(static_cast<std::size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float v =
          colour ? 0.2126f * img.at(x, y, 0) + 0.7152f * img.at(x, y, 1) + 0.0722f * img.at(x, y, 2)
                 : img.at(x, y, 0);
      out[static_cast<std::size_t>(y) * img.width + x] = std::clamp(v, 0.0f, 1.0f);
    }
  return out;
}

StatusOr<GratingDesc> GratingFromProto(const v1::Grating& g, const std::string& at) {
  switch (g.kind_case()) {
    case v1::Grating::kRectAperture:
      return GratingDesc{RectAperture{g.rect_aperture().width(), g.rect_aperture().height()}};
    case v1::Grating::kCircularAperture:
      return GratingDesc{CircularAperture{g.circular_aperture().diameter()}};
    case v1::Grating::kSlit:
      return GratingDesc{Slit{g.slit().width()}};
    case v1::Grating::kDoubleSlit:
      return GratingDesc{DoubleSlit{g.double_slit().width(), g.double_slit().separation()}};
    case v1::Grating::kPinholes: {
      Pinholes p{g.pinholes().diameter(), {}};
      for (const v1::Point2& c : g.pinholes().centers()) p.centers.push_back({c.x(), c.y()});
      return GratingDesc{p};
    }
    case v1::Grating::kAmplitudeGrating: {
      const auto& a = g.amplitude_grating();
      AmplitudeGrating out;
      out.period = a.period();
      if (a.has_duty_cycle()) out.duty_cycle = a.duty_cycle();
      out.profile = a.profile() == v1::AmplitudeGrating::SINUSOIDAL ? AmplitudeProfile::kSinusoidal
                                                                    : AmplitudeProfile::kBinary;
      out.width = a.width();
      out.height = a.height();
      out.orientation = OrientationOf(a.orientation());
      return GratingDesc{out};
    }
    case v1::Grating::kPhaseGrating: {
      const auto& p = g.phase_grating();
      PhaseGrating out;
      out.period = p.period();
      out.profile = p.profile() == v1::PhaseGrating::SINUSOIDAL ? PhaseProfile::kSinusoidal
                    : p.profile() == v1::PhaseGrating::BLAZED   ? PhaseProfile::kBlazed
                                                                : PhaseProfile::kBinary;
      out.relief_depth = p.relief_depth();
      if (p.has_refractive_index()) out.refractive_index = p.refractive_index();
      out.phase_depth = p.phase_depth();
      if (p.has_design_wavelength()) out.design_wavelength = p.design_wavelength();
      if (p.has_duty_cycle()) out.duty_cycle = p.duty_cycle();
      out.width = p.width();
      out.height = p.height();
      out.orientation = OrientationOf(p.orientation());
      return GratingDesc{out};
    }
    case v1::Grating::kCodedAperture: {
      const auto& c = g.coded_aperture();
      CodedAperture out;
      out.pattern =
          c.pattern() == v1::CodedAperture::RANDOM ? CodedPattern::kRandom : CodedPattern::kMura;
      out.cell_size = c.cell_size();
      out.cells = c.cells();
      if (c.has_fill_factor()) out.fill_factor = c.fill_factor();
      out.seed = c.seed();
      return GratingDesc{out};
    }
    case v1::Grating::kImage: {
      const auto& m = g.image();
      for (const auto& [file, bytes] :
           {std::pair{&m.amplitude_file(), "amplitude"}, std::pair{&m.phase_file(), "phase"}}) {
        if (!file->empty()) {
          return InvalidArgumentError(at + ".image." + bytes + "File (" + *file +
                                      ") is read by the fringe CLI: send the PNG bytes in " + at +
                                      ".image." + bytes);
        }
      }
      if (m.amplitude().empty() && m.phase().empty()) {
        return InvalidArgumentError(at + ".image needs amplitude and/or phase PNG bytes");
      }
      ImageMask out;
      out.pixel_pitch = m.pixel_pitch();
      if (!m.amplitude().empty()) {
        FRINGE_ASSIGN_OR_RETURN(
            out.amplitude, Grey(m.amplitude(), at + ".image.amplitude", &out.width, &out.height));
      }
      if (!m.phase().empty()) {
        FRINGE_ASSIGN_OR_RETURN(out.phase,
                                Grey(m.phase(), at + ".image.phase", &out.width, &out.height));
      }
      return GratingDesc{out};
    }
    case v1::Grating::KIND_NOT_SET:
      break;
  }
  return InvalidArgumentError(at +
                              ": exactly one kind is required (rectAperture, circularAperture, "
                              "slit, doubleSlit, pinholes, amplitudeGrating, phaseGrating, "
                              "codedAperture, image)");
}

SourceDesc SourceFromProto(const v1::Source& s) {
  switch (s.kind_case()) {
    case v1::Source::kPointSource:
      return PointSource{s.point_source().x(), s.point_source().y(), s.point_source().distance()};
    case v1::Source::kExtendedSource:
      return ExtendedSource{s.extended_source().diameter(), s.extended_source().distance()};
    case v1::Source::kGaussianBeam:
      return GaussianBeam{s.gaussian_beam().waist(), s.gaussian_beam().waist_distance()};
    case v1::Source::kRotatingBeam:
      return RotatingBeam{s.rotating_beam().waist(), s.rotating_beam().waist_distance()};
    case v1::Source::kPlaneWave:
      return PlaneWave{s.plane_wave().angle_x(), s.plane_wave().angle_y()};
    case v1::Source::KIND_NOT_SET:
      break;
  }
  return PlaneWave{};
}

StatusOr<std::optional<SpectrumDesc>> SpectrumFromProto(const v1::Spectrum& s) {
  const int forms =
      (s.wavelengths_size() > 0) + s.has_band() + s.has_illuminant() + s.has_blackbody();
  if (forms > 1) {
    return InvalidArgumentError(
        "spectrum: give exactly one of wavelengths, band, illuminant or blackbody");
  }
  if (s.weights_size() > 0 && s.wavelengths_size() == 0) {
    return InvalidArgumentError("spectrum.weights needs spectrum.wavelengths");
  }
  if (s.wavelengths_size() > 0) {
    return std::optional<SpectrumDesc>(
        WavelengthList{{s.wavelengths().begin(), s.wavelengths().end()},
                       {s.weights().begin(), s.weights().end()}});
  }
  if (s.has_band()) {
    return std::optional<SpectrumDesc>(Band{s.band().min(), s.band().max(), s.band().count()});
  }
  if (s.has_illuminant()) {
    const auto& i = s.illuminant();
    Illuminant out;
    out.name = i.name() == v1::A   ? IlluminantName::kA
               : i.name() == v1::E ? IlluminantName::kE
                                   : IlluminantName::kD65;
    if (i.has_min()) out.min = i.min();
    if (i.has_max()) out.max = i.max();
    if (i.has_count()) out.count = i.count();
    return std::optional<SpectrumDesc>(out);
  }
  if (s.has_blackbody()) {
    const auto& b = s.blackbody();
    Blackbody out;
    out.temperature = b.temperature();
    if (b.has_min()) out.min = b.min();
    if (b.has_max()) out.max = b.max();
    if (b.has_count()) out.count = b.count();
    return std::optional<SpectrumDesc>(out);
  }
  return std::optional<SpectrumDesc>();
}

}  // namespace

namespace {

// The one table between the core's methods and the proto's.
constexpr std::pair<Method, v1::Method> kMethods[] = {
    {Method::kAuto, v1::AUTO},
    {Method::kWdf, v1::WDF},
    {Method::kFresnel, v1::FRESNEL},
    {Method::kAngularSpectrum, v1::ANGULAR_SPECTRUM},
    {Method::kRayleighSommerfeld, v1::RAYLEIGH_SOMMERFELD},
    {Method::kFraunhofer, v1::FRAUNHOFER},
};

}  // namespace

Method MethodFromProto(v1::Method m) {
  for (const auto& [core, proto] : kMethods)
    if (proto == m) return core;
  return Method::kAuto;
}

v1::Method MethodToProto(Method m) {
  for (const auto& [core, proto] : kMethods)
    if (core == m) return proto;
  return v1::AUTO;
}

StatusOr<SceneDesc> SceneFromProto(const v1::Scene& p) {
  SceneDesc s;
  FRINGE_ASSIGN_OR_RETURN(s.grating, GratingFromProto(p.grating(), "grating"));
  s.source = SourceFromProto(p.source());
  FRINGE_ASSIGN_OR_RETURN(s.spectrum, SpectrumFromProto(p.spectrum()));
  for (int i = 0; i < p.elements_size(); ++i) {
    const v1::Element& e = p.elements(i);
    const std::string at = "elements[" + std::to_string(i) + "]";
    switch (e.kind_case()) {
      case v1::Element::kPropagate:
        s.elements.push_back(PropagateElement{e.propagate().distance()});
        break;
      case v1::Element::kLens:
        s.elements.push_back(LensElement{e.lens().focal_length()});
        break;
      case v1::Element::kGrin:
        s.elements.push_back(GrinElement{e.grin().length(), e.grin().pitch()});
        break;
      case v1::Element::kGrating:
        return UnimplementedError(at +
                                  ".grating: a second grating in the chain is not rendered yet");
      case v1::Element::KIND_NOT_SET:
        return InvalidArgumentError(at + ": exactly one of propagate, lens, grin, grating");
    }
  }
  s.distance = p.distance();
  s.sensor.width = p.sensor().width();
  s.sensor.height = p.sensor().height();
  s.sensor.pixels_x = p.sensor().pixels_x();
  s.sensor.pixels_y = p.sensor().has_pixels_y() ? p.sensor().pixels_y() : 1;
  s.sensor.integrate = p.sensor().integrate();
  s.method = MethodFromProto(p.method());
  if (p.has_tolerance()) s.tolerance = p.tolerance();
  if (p.has_sampling_factor()) {
    s.sampling_factor = p.sampling_factor();
    s.sampling_factor_given = true;
  }
  s.output = p.output() == v1::RGB        ? OutputKind::kRgb
             : p.output() == v1::SPECTRAL ? OutputKind::kSpectral
                                          : OutputKind::kIntensity;
  return s;
}

namespace {

void WarningsToProto(const std::vector<Warning>& warnings, v1::RenderMetadata* out) {
  for (const Warning& w : warnings) {
    v1::Warning* pw = out->add_warnings();
    pw->set_code(WarningCodeName(w.code));
    pw->set_message(w.message);
  }
}

}  // namespace

void DiagnosticsToProto(const RenderDiagnostics& d, v1::RenderMetadata* out) {
  out->set_method(MethodToProto(d.method));
  out->set_reason(d.reason);
  out->set_dimension(DimensionName(d.dimension));
  out->set_dimension_reason(d.dimension_reason);
  v1::Sampling* s = out->mutable_sampling();
  s->set_grating_samples_x(d.grating_samples_x);
  s->set_grating_samples_y(d.grating_samples_y);
  s->set_grating_pitch_x(d.grating_pitch_x);
  s->set_grating_pitch_y(d.grating_pitch_y);
  s->set_wavelengths(d.wavelengths);
  s->set_wavelengths_rendered(d.wavelengths_rendered);
  s->set_wavelength_reason(d.wavelength_reason);
  s->set_coherent_components(d.coherent_components);
  s->set_achromatic_wdf(d.achromatic_wdf);
  s->set_rank(d.rank);
  s->set_wdf_bytes(static_cast<std::int64_t>(d.wdf_bytes));
  s->set_wdf_rows_per_block(d.wdf_rows_per_block);
  out->set_fresnel_number(d.fresnel_number);
  out->set_max_angle(d.max_angle);
  out->set_estimated_error(d.estimated_error);
  out->set_error_basis(d.error_basis);
  out->set_most_negative(d.most_negative);
  if (d.plan_decisions_taken >= 0) {  // rendered from a plan
    out->set_plan_decisions_taken(d.plan_decisions_taken);
    out->set_decisions_made_at_render(d.decisions_made_at_render);
  }
  v1::CacheUse* cache = out->mutable_cache();
  for (StoreTier t : d.store_uses) {
    if (t == StoreTier::kComputed) {
      cache->set_misses(cache->misses() + 1);
    } else {
      cache->set_hits(cache->hits() + 1);
      cache->add_tiers(StoreTierName(t));
    }
  }
  WarningsToProto(d.warnings, out);
}

namespace {

void ErrorBudgetToProto(const std::vector<ErrorPart>& parts, v1::RenderPlan* out) {
  double total = 0;
  for (const ErrorPart& e : parts) {
    v1::ErrorPart* q = out->add_error_budget();
    q->set_part(e.part);
    q->set_estimate(e.estimate);
    q->set_basis(e.basis);
    q->set_measured(e.measured);
    total += e.estimate;
  }
  out->set_error_budget_total(total);
}

}  // namespace

void PlanToProto(const RenderPlan& plan, v1::RenderPlan* out) {
  DiagnosticsToProto(plan.diagnostics, out->mutable_choice());
  out->mutable_choice()->clear_cache();
  out->set_width(plan.width);
  out->set_height(plan.height);
  out->set_channels(plan.channels);
  for (const PlannedPass& p : plan.passes) {
    v1::PlannedPass* q = out->add_passes();
    q->set_what(p.what);
    q->set_method(MethodToProto(p.method));
    q->set_sampling_factor(p.sampling_factor);
    q->set_grating_samples_x(p.samples_x);
    q->set_grating_samples_y(p.samples_y);
    q->set_wavelengths(p.wavelengths);
    q->set_coherent_components(p.components);
    q->set_predicted_seconds(p.seconds);
    q->set_memory_bytes(p.bytes);
  }
  ErrorBudgetToProto(plan.error_budget, out);
  out->set_error_budget_total(plan.error_budget_total);
  out->set_predicted_error(plan.predicted_error);
  out->set_threads(plan.threads);
  out->set_predicted_seconds(plan.predicted_seconds);
  out->set_predicted_max_seconds(plan.predicted_max_seconds);
  out->set_memory_bytes(plan.memory_bytes);
  for (const std::string& c : plan.checks) out->add_checks(c);
  out->set_planning_seconds(plan.planning_seconds);
  out->set_decisions(static_cast<int>(plan.decisions.size()));
}

void RayPlanToProto(const RayPlan& plan, v1::RenderMetadata* out) {
  out->set_method(v1::WDF);
  out->set_dimension(plan.two_d ? "SEPARABLE" : "1D");
  out->set_reason("rays are samples of the grating's WDF");
  out->set_ray_count(plan.rays);
  out->set_binned_error(plan.binned_error);
  out->set_estimated_error(plan.binned_error >= 0 ? plan.binned_error + plan.render_error : 0);
  out->set_error_basis(plan.error_basis);
  // The budget by part: the render's estimate, and the rays' binning
  // against it (measured).
  const std::vector<ErrorPart> budget = RayErrorBudget(plan);
  if (!budget.empty()) {
    ErrorBudgetToProto(budget, out->mutable_plan());
    out->mutable_plan()->set_predicted_error(plan.render_error);
  }
  WarningsToProto(plan.warnings, out);
}

void CacheStatsToProto(const CacheStatsSnapshot& s, v1::CacheStats* out) {
  for (const TierStats& t : s.tiers) {
    v1::CacheTier* p = out->add_tiers();
    p->set_name(t.name);
    p->set_entries(t.entries);
    p->set_bytes(t.bytes);
    p->set_capacity_bytes(t.capacity_bytes);
    p->set_hits(t.hits);
    p->set_misses(t.misses);
    p->set_evictions(t.evictions);
    p->set_corrupt(t.corrupt);
    p->set_errors(t.errors);
    p->set_available(t.available);
    p->set_problem(t.problem);
    p->set_swept(t.swept);
  }
  out->set_computations(s.computations);
  out->set_shared_waits(s.shared_waits);
}

StatusOr<SweepAxis> SweepAxisFromProto(const v1::SweepAxis& axis) {
  SweepAxis a;
  switch (axis.parameter()) {
    case v1::DISTANCE:
      a.parameter = SweepParameter::kDistance;
      break;
    case v1::ANGLE_X:
      a.parameter = SweepParameter::kAngleX;
      break;
    case v1::SOURCE_X:
      a.parameter = SweepParameter::kSourceX;
      break;
    case v1::WAVELENGTH:
      a.parameter = SweepParameter::kWavelength;
      break;
    default:
      return InvalidArgumentError(
          "axis.parameter must be DISTANCE, ANGLE_X, SOURCE_X or WAVELENGTH, got " +
          std::to_string(static_cast<int>(axis.parameter())));
  }
  a.first = axis.first();
  a.last = axis.last();
  a.count = axis.count();
  return a;
}

grpc::Status ToGrpc(const Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(static_cast<int>(status.code())),
                      status.message());
}

}  // namespace fringe::server
