#include "fringe/phase_space/wdf_store.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>

namespace fringe {
namespace {

const char* Name(Orientation o) {
  return o == Orientation::kX ? "X" : (o == Orientation::kY ? "Y" : "XY");
}

// Appends name=value fields in a fixed order.
class Fields {
 public:
  explicit Fields(const char* kind) { out_ << kind << "{"; }
  Fields& Add(const char* name, double v) {
    out_ << name << "=" << CanonicalNumber(v) << ";";
    return *this;
  }
  Fields& Add(const char* name, const std::string& v) {
    out_ << name << "=" << v << ";";
    return *this;
  }
  Fields& Add(const char* name, const std::vector<float>& v) {
    return Add(name, ContentHash(std::string_view(reinterpret_cast<const char*>(v.data()),
                                                  v.size() * sizeof(float))));
  }
  std::string Done() {
    out_ << "}";
    return out_.str();
  }

 private:
  std::ostringstream out_;
};

}  // namespace

PreparedWdfStore::Found MemoryWdfStore::GetOrCompute(const std::string& key,
                                                     const std::function<ShearableWdf()>& compute) {
  if (auto it = held_.find(key); it != held_.end()) return {it->second, StoreTier::kMemory};
  auto w = std::make_shared<const ShearableWdf>(compute());
  held_[key] = w;
  return {w, StoreTier::kComputed};
}

StatusOr<PreparedWdfStore::FoundObject> MemoryWdfStore::GetOrComputeObject(
    const std::string& key, const std::function<StatusOr<Computed>()>& compute,
    const ObjectCodec* codec) {
  (void)codec;  // one process's memory: nothing to encode
  if (auto it = objects_.find(key); it != objects_.end()) {
    return FoundObject{it->second, StoreTier::kMemory};
  }
  FRINGE_ASSIGN_OR_RETURN(Computed c, compute());
  objects_[key] = c.object;
  return FoundObject{std::move(c.object), StoreTier::kComputed};
}

const char* StoreTierName(StoreTier tier) {
  switch (tier) {
    case StoreTier::kComputed:
      return "computed";
    case StoreTier::kMemory:
      return "memory";
    case StoreTier::kDisk:
      return "disk";
    case StoreTier::kShared:
      return "shared";
    case StoreTier::kRemote:
      return "redis";
  }
  return "?";
}

std::string CanonicalNumber(double v) {
  if (v == 0) return "0";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string CanonicalGrating(const GratingDesc& g) {
  struct Visitor {
    std::string operator()(const RectAperture& r) const {
      return Fields("rectAperture").Add("width", r.width).Add("height", r.height).Done();
    }
    std::string operator()(const CircularAperture& c) const {
      return Fields("circularAperture").Add("diameter", c.diameter).Done();
    }
    std::string operator()(const Slit& s) const {
      return Fields("slit").Add("width", s.width).Done();
    }
    std::string operator()(const DoubleSlit& d) const {
      return Fields("doubleSlit").Add("width", d.width).Add("separation", d.separation).Done();
    }
    std::string operator()(const Pinholes& p) const {
      Fields f("pinholes");
      f.Add("diameter", p.diameter);
      for (const Point2& c : p.centers) f.Add("x", c.x).Add("y", c.y);
      return f.Done();
    }
    std::string operator()(const AmplitudeGrating& a) const {
      return Fields("amplitudeGrating")
          .Add("period", a.period)
          .Add("dutyCycle", a.duty_cycle)
          .Add("profile", a.profile == AmplitudeProfile::kBinary ? "BINARY" : "SINUSOIDAL")
          .Add("width", a.width)
          .Add("height", a.height)
          .Add("orientation", Name(a.orientation))
          .Done();
    }
    std::string operator()(const PhaseGrating& p) const {
      const char* profile = p.profile == PhaseProfile::kBinary       ? "BINARY"
                            : p.profile == PhaseProfile::kSinusoidal ? "SINUSOIDAL"
                                                                     : "BLAZED";
      return Fields("phaseGrating")
          .Add("period", p.period)
          .Add("profile", profile)
          .Add("reliefDepth", p.relief_depth)
          .Add("refractiveIndex", p.refractive_index)
          .Add("phaseDepth", p.phase_depth)
          .Add("designWavelength", p.design_wavelength)
          .Add("dutyCycle", p.duty_cycle)
          .Add("width", p.width)
          .Add("height", p.height)
          .Add("orientation", Name(p.orientation))
          .Done();
    }
    std::string operator()(const CodedAperture& c) const {
      return Fields("codedAperture")
          .Add("pattern", c.pattern == CodedPattern::kMura ? "MURA" : "RANDOM")
          .Add("cellSize", c.cell_size)
          .Add("cells", c.cells)
          .Add("fillFactor", c.pattern == CodedPattern::kRandom ? c.fill_factor : 0.0)
          .Add("seed", c.pattern == CodedPattern::kRandom ? std::to_string(c.seed) : "0")
          .Done();
    }
    std::string operator()(const ImageMask& m) const {
      return Fields("image")
          .Add("width", m.width)
          .Add("height", m.height)
          .Add("amplitude", m.amplitude)
          .Add("phase", m.phase)
          .Add("pixelPitch", m.pixel_pitch)
          .Done();
    }
  };
  return std::visit(Visitor{}, g);
}

std::string CanonicalSource(const SourceDesc& s) {
  struct Visitor {
    std::string operator()(const PlaneWave& p) const {
      return Fields("planeWave").Add("angleX", p.angle_x).Add("angleY", p.angle_y).Done();
    }
    std::string operator()(const PointSource& p) const {
      return Fields("pointSource").Add("x", p.x).Add("y", p.y).Add("distance", p.distance).Done();
    }
    std::string operator()(const ExtendedSource& e) const {
      return Fields("extendedSource")
          .Add("diameter", e.diameter)
          .Add("distance", e.distance)
          .Done();
    }
    std::string operator()(const GaussianBeam& g) const {
      return Fields("gaussianBeam")
          .Add("waist", g.waist)
          .Add("waistDistance", g.waist_distance)
          .Done();
    }
    std::string operator()(const RotatingBeam& g) const {
      return Fields("rotatingBeam")
          .Add("waist", g.waist)
          .Add("waistDistance", g.waist_distance)
          .Done();
    }
  };
  return std::visit(Visitor{}, s);
}

std::string CanonicalElements(const std::vector<ElementDesc>& elements) {
  struct Visitor {
    std::string operator()(const PropagateElement& p) const {
      return Fields("propagate").Add("distance", p.distance).Done();
    }
    std::string operator()(const LensElement& l) const {
      return Fields("lens").Add("focalLength", l.focal_length).Done();
    }
    std::string operator()(const GrinElement& g) const {
      return Fields("grin").Add("length", g.length).Add("pitch", g.pitch).Done();
    }
  };
  std::string out = "[";
  for (const ElementDesc& e : elements) out += std::visit(Visitor{}, e);
  return out + "]";
}

std::string ContentHash(std::string_view text) {
  std::uint64_t a = 0xcbf29ce484222325ULL, b = 0x84222325cbf29ce4ULL;
  for (unsigned char c : text) {
    a = (a ^ c) * 0x100000001b3ULL;
    b = (b ^ (c + 0x9eU)) * 0x100000001b3ULL;
    b ^= b >> 29;
  }
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(a),
                static_cast<unsigned long long>(b));
  return buf;
}

}  // namespace fringe
