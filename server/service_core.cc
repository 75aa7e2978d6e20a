#include "service_core.h"

#include <spdlog/spdlog.h>

#include <bit>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <optional>
#include <thread>

#include "convert.h"
#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/base/scratch_pool.h"
#include "fringe/phase_space/phase_space_picture.h"
#include "fringe/phase_space/scene_wdf.h"
#include "image_file.h"
#include "output_file.h"

namespace fringe::server {
namespace {

static_assert(std::endian::native == std::endian::little, "float chunks are little-endian");

constexpr std::size_t kChunkBytes = (1u << 20) - 256;   // an image chunk's data, <= 1 MiB
constexpr std::size_t kMaxUnaryBytes = (7u << 20) / 2;  // under gRPC's 4 MiB default
constexpr int kDefaultRayBatch = 65536;

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// Sets `cancel` within ~10 ms of the client going away (cancelling, its
// deadline passing, its connection closing); wakes at once when the request
// is done (a sleeping watcher had held every reply up to 10 ms on its join).
class CancelWatch {
 public:
  explicit CancelWatch(std::function<bool()> gone)
      : thread_([this, gone = std::move(gone)] {
          if (!gone) return;
          std::unique_lock lock(mu_);
          while (!done_) {
            if (gone()) {
              cancel_ = true;
              return;
            }
            wake_.wait_for(lock, std::chrono::milliseconds(10));
          }
        }) {}
  ~CancelWatch() {
    {
      std::lock_guard lock(mu_);
      done_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }
  std::atomic<bool>& flag() { return cancel_; }

 private:
  std::atomic<bool> cancel_{false};
  std::mutex mu_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;  // last: starts once the members above exist
};

// Progress events on a stream: the first at once, then at most one per
// 100 ms (a blocking write per event cost a fast render 10 % of its time).
template <typename Response>
std::function<void(const std::string&, double)> ProgressWriter(const Sink<Response>* out,
                                                               std::atomic<bool>* cancel) {
  auto last = std::make_shared<Clock::time_point>();
  auto sent = std::make_shared<bool>(false);
  auto last_stage = std::make_shared<std::string>();
  return [=](const std::string& stage, double fraction) {
    const auto now = Clock::now();
    // At most one update of a stage every 100 ms; a new stage (a new pass)
    // always goes out.
    if (*sent && stage == *last_stage && now - *last < std::chrono::milliseconds(100)) return;
    *sent = true;
    *last = now;
    *last_stage = stage;
    Response r;
    r.mutable_progress()->set_stage(stage);
    r.mutable_progress()->set_fraction(fraction);
    if (!(*out)(r)) *cancel = true;  // the client has gone
  };
}

Status Gone() { return CancelledError("client went away"); }

Status Busy(int limit) {
  return ResourceExhaustedError("server is busy: max-concurrent-renders (" + std::to_string(limit) +
                                ") renders are in flight; retry later");
}

// The display picture of a render: Y as it is, RGB as linear sRGB, a
// spectral image as the sum of its planes; PNG, scaled to its peak.
StatusOr<std::string> DisplayPng(const RenderedImage& img) {
  const bool keep = img.channels == 1 || img.channels == 3;
  Image pic(img.width, img.height, keep ? img.channel_names : std::vector<std::string>{"Y"},
            ImageEncoding::kLinear);
  const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
  for (std::size_t p = 0; p < n; ++p) {
    if (keep) {
      for (int c = 0; c < img.channels; ++c) {
        pic.pixels[p * img.channels + c] = img.pixels[p * img.channels + c];
      }
    } else {
      float sum = 0;
      for (int c = 0; c < img.channels; ++c) sum += img.pixels[p * img.channels + c];
      pic.pixels[p] = sum;
    }
  }
  return EncodeImage(pic, ".png");
}

// `total` items in pieces of at most `per` (one empty piece when there are
// none), each made into a response by fill(response, offset, n, last);
// false when the client has gone.
template <typename Response, typename Fill>
bool SendPieces(std::size_t total, std::size_t per, const Call& call, const Sink<Response>& out,
                const Fill& fill) {
  for (std::size_t offset = 0; offset < total || offset == 0; offset += per) {
    const std::size_t n = std::min(per, total - offset);
    Response r;
    fill(&r, offset, n, offset + n >= total);
    if ((call.client_gone && call.client_gone()) || !out(r)) return false;
    if (total == 0) break;
  }
  return true;
}

// An image's floats as chunks (one empty last chunk when omitted).
template <typename Response>
bool SendChunks(const std::vector<float>& pixels, bool omit, const Call& call,
                const Sink<Response>& out) {
  return SendPieces(omit ? 0 : pixels.size(), kChunkBytes / sizeof(float), call, out,
                    [&](Response* r, std::size_t offset, std::size_t n, bool last) {
                      v1::ImageChunk* c = r->mutable_chunk();
                      c->set_offset(static_cast<std::int64_t>(offset));
                      c->set_data(reinterpret_cast<const char*>(pixels.data() + offset),
                                  n * sizeof(float));
                      c->set_last(last);
                    });
}

// A file's bytes as FileChunk events (`name`: a folder's file).
template <typename Response>
bool SendFile(const std::string& bytes, const std::string& name, const Call& call,
              const Sink<Response>& out) {
  return SendPieces(bytes.size(), kChunkBytes, call, out,
                    [&](Response* r, std::size_t offset, std::size_t n, bool last) {
                      v1::FileChunk* f = r->mutable_file();
                      f->set_offset(static_cast<std::int64_t>(offset));
                      f->set_data(bytes.data() + offset, n);
                      f->set_last(last);
                      f->set_size(static_cast<std::int64_t>(bytes.size()));
                      f->set_name(name);
                    });
}

// A rendered image for a file (its pixels moved: the floats were sent).
Image FileImage(RenderedImage&& image) {
  Image out;
  out.width = image.width;
  out.height = image.height;
  out.channels = image.channel_names;
  out.pixels = std::move(image.pixels);
  return out;
}

const std::vector<std::string>& kFileFormats = kImageExtensions;  // the CLI's (output_path.h)
// A file's pixels (a render's, or a sweep's carpet or stack, held whole
// until its last plane): the CLI's bound (output_path.h).
constexpr auto kMaxSweepFileBytes = static_cast<std::size_t>(kMaxServedFileBytes);

void ImageInfoOf(const RenderedImage& image, bool omit_floats, v1::ImageInfo* info) {
  info->set_width(image.width);
  info->set_height(image.height);
  info->set_channels(image.channels);
  for (const std::string& n : image.channel_names) info->add_channel_names(n);
  for (double l : image.wavelengths) info->add_wavelengths(l);
  info->set_float_count(omit_floats ? 0 : static_cast<std::int64_t>(image.pixels.size()));
}

StatusOr<SceneDesc> SceneOf(const v1::Scene& scene, const RenderLimits& limits) {
  FRINGE_ASSIGN_OR_RETURN(SceneDesc s, SceneFromProto(scene));
  FRINGE_RETURN_IF_ERROR(ValidateScene(s, limits));
  return s;
}

}  // namespace

class ServiceCore::Admission {
 public:
  Admission(std::atomic<int>* in_flight, int limit) : in_flight_(in_flight) {
    admitted_ = in_flight_->fetch_add(1) < limit;
    if (!admitted_) in_flight_->fetch_sub(1);
  }
  ~Admission() {
    if (admitted_) in_flight_->fetch_sub(1);
  }
  bool admitted() const { return admitted_; }

 private:
  std::atomic<int>* in_flight_;
  bool admitted_ = false;
};

ServiceCore::ServiceCore(ServiceConfig config)
    : config_(std::move(config)), cache_(config_.cache) {}

Status ServiceCore::Admit(const char* rpc, Call& call) {
  if (!call.request_id.empty()) {
    call.request_id.resize(std::min<std::size_t>(call.request_id.size(), 64));
  } else {
    std::string id = "r";  // (not "r" + ...: GCC 12's -Wrestrict misfires on it)
    id += std::to_string(requests_.fetch_add(1) + 1);
    call.request_id = id;
  }
  return Finish(rpc, call, 0, config_.tokens.Check(call.authorization), /*count_ok=*/false);
}

Status ServiceCore::Finish(const char* rpc, const Call& call, double seconds, const Status& status,
                           bool count_ok) {
  if (!status.ok() || count_ok) metrics_.CountRequest(rpc, call.transport, status.code());
  if (!status.ok()) {
    spdlog::info("[{}] {} failed after {:.3f} s: {}", call.request_id, rpc, seconds,
                 status.ToString());
  }
  return status;
}

std::string ServiceCore::MetricsText() { return metrics_.Text(cache_.Stats(), in_flight_.load()); }

Status ServiceCore::Render(const v1::RenderRequest& request, Call& call,
                           const Sink<v1::RenderResponse>& out) {
  const auto start = Clock::now();
  FRINGE_RETURN_IF_ERROR(Admit("Render", call));
  const std::string& id = call.request_id;
  StatusOr<SceneDesc> scene = SceneOf(request.scene(), config_.limits);
  if (!scene.ok()) return Finish("Render", call, Seconds(start), scene.status());
  if (!request.file_format().empty()) {
    Status s = CheckFileFormat(request.file_format(), kFileFormats,
                               request.scene().output() == v1::SPECTRAL, "fileFormat");
    const double bytes =
        4.0 * scene->sensor.pixels_x * scene->sensor.pixels_y * OutputChannels(*scene);
    if (s.ok() && bytes > kMaxSweepFileBytes) {
      s = ResourceExhaustedError("the " + request.file_format() + " file would hold " +
                                 std::to_string(static_cast<long long>(bytes)) +
                                 " bytes of pixels, over the server's " +
                                 std::to_string(kMaxSweepFileBytes >> 20) +
                                 " MiB: ask for the floats (.f32)");
    }
    if (!s.ok()) return Finish("Render", call, Seconds(start), s);
  }
  Admission slot(&in_flight_, config_.max_concurrent_renders);
  if (!slot.admitted()) {
    spdlog::warn("[{}] Render refused: {} renders in flight", id, config_.max_concurrent_renders);
    return Finish("Render", call, Seconds(start), Busy(config_.max_concurrent_renders));
  }
  const double queued = Seconds(start);
  CancelWatch watch(call.client_gone);
  RenderOptions options = OptionsFor(&watch.flag());
  // The plan first (milliseconds): the response reports it beside what the
  // render measured.
  StatusOr<RenderPlan> plan = PlanScene(*scene, options);
  if (!plan.ok()) spdlog::debug("[{}] Render: no plan ({})", id, plan.status().ToString());
  // One overall bar over the ladder's passes, weighed by the plan.
  options.progress =
      PassProgress(plan.ok() ? &*plan : nullptr, ProgressWriter(&out, &watch.flag()));
  const auto compute_start = Clock::now();
  // The render takes the plan's choices rather than making them again.
  StatusOr<RenderedImage> image =
      plan.ok() ? RenderPlanned(*scene, *plan, options) : RenderScene(*scene, options);
  const double compute = Seconds(compute_start);
  if (!image.ok()) return Finish("Render", call, Seconds(start), image.status());
  metrics_.ObserveRender(image->diagnostics.method, compute);
  v1::RenderResponse head;
  v1::RenderResult* result = head.mutable_result();
  ImageInfoOf(*image, request.omit_floats(), result->mutable_info());
  if (request.png()) {
    StatusOr<std::string> png = DisplayPng(*image);
    if (!png.ok()) return Finish("Render", call, Seconds(start), png.status());
    result->set_png(*std::move(png));
  }
  v1::RenderMetadata* meta = result->mutable_metadata();
  DiagnosticsToProto(image->diagnostics, meta);
  meta->set_request_id(id);
  meta->set_server_version(FRINGE_VERSION);
  meta->mutable_timings()->set_queue_seconds(queued);
  meta->mutable_timings()->set_compute_seconds(compute);
  meta->mutable_timings()->set_total_seconds(Seconds(start));
  if (plan.ok()) PlanToProto(*plan, meta->mutable_plan());
  if (!out(head)) return Finish("Render", call, Seconds(start), Gone());
  if (!SendChunks(image->pixels, request.omit_floats(), call, out)) {
    return Finish("Render", call, Seconds(start), Gone());
  }
  if (!request.file_format().empty()) {
    Image file_image = FileImage(std::move(*image));
    StatusOr<std::string> file = RenderFile(request.scene(), &file_image, request.file_format());
    GiveBack(std::move(file_image.pixels));  // for the next render's pixels
    if (!file.ok()) return Finish("Render", call, Seconds(start), file.status());
    if (!SendFile(*file, "", call, out)) return Finish("Render", call, Seconds(start), Gone());
  } else {
    GiveBack(std::move(image->pixels));
  }
  spdlog::info("[{}] Render {}x{}x{} method={} dimension={} compute={:.3f}s total={:.3f}s via {}",
               id, image->width, image->height, image->channels,
               MethodName(image->diagnostics.method), DimensionName(image->diagnostics.dimension),
               compute, Seconds(start), call.transport);
  return Finish("Render", call, Seconds(start), OkStatus());
}

RenderOptions ServiceCore::OptionsFor(const std::atomic<bool>* cancel) {
  RenderOptions options;
  options.threads = config_.threads;
  options.limits = config_.limits;
  options.cancel = cancel;
  options.store = &cache_;
  return options;
}

Status ServiceCore::Plan(const v1::PlanRequest& request, Call& call, v1::RenderPlan* response) {
  const auto start = Clock::now();
  FRINGE_RETURN_IF_ERROR(Admit("Plan", call));
  StatusOr<SceneDesc> scene = SceneOf(request.scene(), config_.limits);
  if (!scene.ok()) return Finish("Plan", call, Seconds(start), scene.status());
  CancelWatch watch(call.client_gone);
  StatusOr<RenderPlan> plan = PlanScene(*scene, OptionsFor(&watch.flag()));
  if (!plan.ok()) return Finish("Plan", call, Seconds(start), plan.status());
  PlanToProto(*plan, response);
  response->mutable_choice()->set_request_id(call.request_id);
  response->mutable_choice()->set_server_version(FRINGE_VERSION);
  spdlog::info("[{}] Plan {}x{} method={} dimension={} predicted={:.3f}s planned in {:.4f}s via {}",
               call.request_id, plan->width, plan->height, MethodName(plan->diagnostics.method),
               DimensionName(plan->diagnostics.dimension), plan->predicted_seconds,
               plan->planning_seconds, call.transport);
  return Finish("Plan", call, Seconds(start), OkStatus());
}

Status ServiceCore::RenderRays(const v1::RaysRequest& request, Call& call,
                               const Sink<v1::RaysResponse>& out) {
  const auto start = Clock::now();
  FRINGE_RETURN_IF_ERROR(Admit("RenderRays", call));
  StatusOr<SceneDesc> scene = SceneOf(request.scene(), config_.limits);
  if (!scene.ok()) return Finish("RenderRays", call, Seconds(start), scene.status());
  if (request.batch_size() < 0) {
    return Finish("RenderRays", call, Seconds(start),
                  InvalidArgumentError("batchSize must be >= 0, got " +
                                       std::to_string(request.batch_size())));
  }
  Admission slot(&in_flight_, config_.max_concurrent_renders);
  if (!slot.admitted()) {
    return Finish("RenderRays", call, Seconds(start), Busy(config_.max_concurrent_renders));
  }
  StatusOr<RayPlan> plan = [&] {
    // Planning may take seconds (the doublings' draws, a 4D stream's
    // weighing): a client that goes away stops it and frees its slot.
    CancelWatch watch(call.client_gone);
    RaySamplingOptions o;
    o.count = request.count();
    o.seed = request.seed() != 0 ? request.seed() : 1;
    o.cancel = &watch.flag();
    return PlanSceneRays(*scene, o, config_.max_rays, config_.limits, request.tolerance());
  }();
  if (!plan.ok()) return Finish("RenderRays", call, Seconds(start), plan.status());
  v1::RaysResponse head;
  RayPlanToProto(*plan, head.mutable_metadata());
  head.mutable_metadata()->set_request_id(call.request_id);
  head.mutable_metadata()->set_server_version(FRINGE_VERSION);
  head.mutable_metadata()->mutable_timings()->set_compute_seconds(Seconds(start));
  if (!out(head)) return Finish("RenderRays", call, Seconds(start), Gone());
  const std::size_t batch = request.batch_size() > 0
                                ? static_cast<std::size_t>(request.batch_size())
                                : static_cast<std::size_t>(kDefaultRayBatch);
  const std::size_t per = std::min<std::size_t>(batch, kChunkBytes / (6 * sizeof(double)));
  // Streamed as drawn: the server holds one batch, not the whole count.
  const Status streamed = EmitRays(*plan, per, [&](const RayBatch& rays) {
    v1::RaysResponse r;
    v1::RayBatch* b = r.mutable_batch();
    b->mutable_x()->Add(rays.x.begin(), rays.x.end());
    b->mutable_y()->Add(rays.y.begin(), rays.y.end());
    b->mutable_dir_x()->Add(rays.dir_x.begin(), rays.dir_x.end());
    b->mutable_dir_y()->Add(rays.dir_y.begin(), rays.dir_y.end());
    b->mutable_wavelength()->Add(rays.wavelength.begin(), rays.wavelength.end());
    b->mutable_weight()->Add(rays.weight.begin(), rays.weight.end());
    return !(call.client_gone && call.client_gone()) && out(r);
  });
  if (!streamed.ok()) return Finish("RenderRays", call, Seconds(start), Gone());
  spdlog::info("[{}] RenderRays {} rays (binned miss {:.2g}) in {:.3f}s via {}", call.request_id,
               plan->rays, plan->binned_error, Seconds(start), call.transport);
  return Finish("RenderRays", call, Seconds(start), OkStatus());
}

Status ServiceCore::RenderSweep(const v1::SweepRequest& request, Call& call,
                                const Sink<v1::SweepResponse>& out) {
  const auto start = Clock::now();
  FRINGE_RETURN_IF_ERROR(Admit("RenderSweep", call));
  const auto fail = [&](const Status& s) { return Finish("RenderSweep", call, Seconds(start), s); };
  StatusOr<SceneDesc> scene = SceneOf(request.scene(), config_.limits);
  if (!scene.ok()) return fail(scene.status());
  const StatusOr<SweepAxis> parsed = SweepAxisFromProto(request.axis());
  if (!parsed.ok()) return fail(parsed.status());
  const SweepAxis& axis = *parsed;
  // Refused before a slot is taken: the range, and the planes' scenes.
  if (Status s = ValidateSweep(*scene, axis, config_.limits, config_.max_sweep_planes); !s.ok()) {
    return fail(s);
  }
  // The file the CLI writes: a carpet (line), a stack (2D), or a folder's PNGs.
  const std::string& format = request.file_format();
  const bool folder = format == "/";
  const bool spectral = request.scene().output() == v1::SPECTRAL;
  if (!format.empty() && !folder) {
    const bool line = request.scene().sensor().pixels_y() <= 1;
    if (Status s = CheckFileFormat(format, line ? kFileFormats : std::vector<std::string>{".exr"},
                                   spectral, "fileFormat");
        !s.ok()) {
      return fail(line ? s
                       : InvalidArgumentError(s.message() +
                                              " (a 2D sweep's file is a stack: \".exr\", or "
                                              "\"/\" for a PNG a plane)"));
    }
  }
  if (folder && spectral) {
    return fail(InvalidArgumentError(
        "fileFormat \"/\" (a PNG a plane) cannot hold a SPECTRAL sweep: ask for \".exr\""));
  }
  if (!format.empty() && !folder && !request.plan_only()) {
    // The file is held whole until the last plane: refused before any work.
    const double bytes = 4.0 * scene->sensor.pixels_x * scene->sensor.pixels_y *
                         OutputChannels(*scene) * axis.count;
    if (bytes > kMaxSweepFileBytes) {
      return fail(ResourceExhaustedError(
          "the sweep's file would hold " + std::to_string(static_cast<long long>(bytes)) +
          " bytes of planes, over the server's " + std::to_string(kMaxSweepFileBytes >> 20) +
          " MiB: ask for fileFormat \"/\" (a PNG a plane) or fewer planes"));
    }
  }
  // The sweep holds one render slot for all its planes; a dry run none.
  std::optional<Admission> slot;
  if (!request.plan_only()) {
    slot.emplace(&in_flight_, config_.max_concurrent_renders);
    if (!slot->admitted()) return fail(Busy(config_.max_concurrent_renders));
  }
  const double queued = Seconds(start);
  CancelWatch watch(call.client_gone);
  RenderOptions options = OptionsFor(&watch.flag());
  options.progress = ProgressWriter(&out, &watch.flag());
  bool gone = false;
  Status file_status = OkStatus();
  v1::SweepInfo sent_info;
  std::optional<SweepFile> file;
  SweepSink sink;
  sink.start = [&](const SweepChoice& c) {
    v1::SweepResponse r;
    v1::SweepInfo* info = r.mutable_info();
    *info->mutable_axis() = request.axis();
    for (int i = 0; i < axis.count; ++i) info->add_values(SweepValue(axis, i));
    info->set_method(MethodToProto(c.method));
    info->set_reason(c.reason);
    info->set_reuse(c.reuse);
    info->set_predicted_seconds(c.predicted_seconds);
    info->set_field(SweepFieldName(axis.parameter));
    info->set_unit(SweepUnit(axis.parameter));
    v1::ImageInfo* plane = info->mutable_plane();
    plane->set_width(c.width);
    plane->set_height(c.height);
    plane->set_channels(c.channels);
    plane->set_float_count(request.omit_floats() ? 0
                                                 : static_cast<std::int64_t>(plane->width()) *
                                                       plane->height() * plane->channels());
    if (!format.empty() && !folder && !request.plan_only()) {
      sent_info = *info;
      file.emplace(request, sent_info);
    }
    gone = !out(r);
    return !gone;
  };
  // Each plane's time: since the last one was sent (the first: since the
  // sweep began), the wait on a slow client included.
  auto previous = Clock::now();
  sink.plane = [&](int index, double value, RenderedImage&& img) {
    const auto now = Clock::now();
    v1::SweepResponse r;
    v1::SweepPlane* p = r.mutable_plane();
    p->set_index(index);
    p->set_value(value);
    v1::RenderMetadata* meta = p->mutable_metadata();
    DiagnosticsToProto(img.diagnostics, meta);
    meta->set_request_id(call.request_id);
    meta->set_server_version(FRINGE_VERSION);
    meta->mutable_timings()->set_compute_seconds(
        std::chrono::duration<double>(now - previous).count());
    meta->mutable_timings()->set_total_seconds(Seconds(start));
    previous = now;
    if (request.png()) {
      StatusOr<std::string> png = DisplayPng(img);
      if (png.ok()) p->set_png(*std::move(png));
    }
    ImageInfoOf(img, request.omit_floats(), p->mutable_info());
    gone = !out(r) || !SendChunks(img.pixels, request.omit_floats(), call, out);
    if (gone) return false;
    if (folder) {
      Image plane = FileImage(std::move(img));
      StatusOr<std::string> png = SweepPlanePng(plane);
      GiveBack(std::move(plane.pixels));
      if (!png.ok()) {
        file_status = png.status();
        return false;
      }
      gone = !SendFile(*png, SweepPlaneName(index), call, out);
    } else if (file) {
      file->Add(FileImage(std::move(img)));
    } else {
      GiveBack(std::move(img.pixels));
    }
    return !gone;
  };
  StatusOr<SweepResult> result = [&]() -> StatusOr<SweepResult> {
    if (!request.plan_only()) {
      return ::fringe::RenderSweep(*scene, axis, options, sink, config_.max_sweep_planes);
    }
    FRINGE_ASSIGN_OR_RETURN(SweepChoice c,
                            PlanSweep(*scene, axis, options, config_.max_sweep_planes));
    sink.start(c);
    SweepResult planned;
    planned.choice = std::move(c);
    return planned;
  }();
  if (!file_status.ok()) return fail(file_status);
  if (gone) return fail(Gone());
  if (!result.ok()) return fail(result.status());
  if (!request.plan_only()) metrics_.ObserveRender(result->choice.method, result->compute_seconds);
  if (file) {
    StatusOr<std::string> bytes = file->Finish();
    file.reset();  // the planes go before the file is sent
    if (!bytes.ok()) return fail(bytes.status());
    if (!SendFile(*bytes, "", call, out)) return fail(Gone());
  }
  v1::SweepResponse done;
  v1::SweepSummary* summary = done.mutable_summary();
  summary->set_planes(result->planes);
  summary->set_check_difference(result->check_difference);
  for (int i : result->checked_planes) summary->add_checked_planes(i);
  summary->mutable_timings()->set_queue_seconds(queued);
  summary->mutable_timings()->set_compute_seconds(result->compute_seconds);
  summary->mutable_timings()->set_total_seconds(Seconds(start));
  if (!out(done)) return fail(Gone());
  spdlog::info("[{}] RenderSweep {} planes of {} method={} compute={:.3f}s total={:.3f}s via {}",
               call.request_id, result->planes, SweepParameterName(axis.parameter),
               MethodName(result->choice.method), result->compute_seconds, Seconds(start),
               call.transport);
  return Finish("RenderSweep", call, Seconds(start), OkStatus());
}

Status ServiceCore::ComputeWdf(const v1::WdfRequest& request, Call& call,
                               v1::WdfResponse* response) {
  const auto start = Clock::now();
  FRINGE_RETURN_IF_ERROR(Admit("ComputeWdf", call));
  const auto fail = [&](const Status& s) { return Finish("ComputeWdf", call, Seconds(start), s); };
  StatusOr<SceneDesc> scene = SceneOf(request.scene(), config_.limits);
  if (!scene.ok()) return fail(scene.status());
  if (request.samples() < 0) {
    return fail(
        InvalidArgumentError("samples must be >= 0, got " + std::to_string(request.samples())));
  }
  if (!request.file_format().empty()) {
    if (Status s = CheckFileFormat(request.file_format(), {".exr", ".tif", ".tiff"}, false,
                                   "fileFormat");
        !s.ok() || request.picture()) {
      return fail(s.ok() ? InvalidArgumentError("fileFormat and picture are both given: the "
                                                "picture is the PNG; keep one")
                         : InvalidArgumentError(s.message() + " (the PNG is picture: true)"));
    }
  }
  // The PNG, or the float data, within what a reply may carry.
  auto reply = [&](const Image& picture, const auto& values,  // doubles (2D) or floats (4D)
                   const std::string& what) -> Status {
    if (request.picture()) {
      FRINGE_ASSIGN_OR_RETURN(std::string png, EncodeImage(picture, ".png"));
      if (png.size() > kMaxUnaryBytes) {
        return ResourceExhaustedError("the WDF picture of " + what + " is " +
                                      std::to_string(png.size()) +
                                      " bytes, over the 3.5 MiB a reply may carry: ask for "
                                      "fewer samples");
      }
      response->set_png(std::move(png));
      return OkStatus();
    }
    const std::size_t bytes = values.size() * sizeof(float);
    if (bytes > kMaxUnaryBytes) {
      return ResourceExhaustedError("the WDF's float data of " + what + " is " +
                                    std::to_string(bytes) +
                                    " bytes, over the 3.5 MiB a reply may carry: ask for "
                                    "picture, or fewer samples");
    }
    std::string data(bytes, '\0');
    for (std::size_t i = 0; i < values.size(); ++i) {
      const float v = static_cast<float>(values[i]);
      std::memcpy(data.data() + i * sizeof(float), &v, sizeof(float));
    }
    response->set_values(std::move(data));
    return OkStatus();
  };
  v1::RenderMetadata* meta = response->mutable_metadata();
  if (request.four_d()) {
    if (request.samples_y() < 0) {
      return fail(InvalidArgumentError("samplesY must be >= 0, got " +
                                       std::to_string(request.samples_y())));
    }
    // Floats over what a reply carries are refused before they are made
    // (each axis's directions are as many as its samples).
    const double nx = request.samples() > 0 ? request.samples() : kDefaultWdf4DSamples,
                 ny = request.samples_y() > 0 ? request.samples_y() : nx;
    if (!request.picture() && nx * nx * ny * ny * sizeof(float) > kMaxUnaryBytes) {
      return fail(ResourceExhaustedError(
          "the 4D WDF's float data of " + std::to_string(static_cast<int>(nx)) + " x " +
          std::to_string(static_cast<int>(ny)) + " samples would be " +
          FormatNumber(nx * nx * ny * ny * sizeof(float), 2) +
          " bytes, over the 3.5 MiB a reply may carry: ask for picture, or at most 30 x 30 "
          "samples"));
    }
    StatusOr<FoundSceneWdf4D> found =
        FindOrComputeSceneWdf4D(*scene, request.samples(), request.samples_y(), config_.limits,
                                request.at_sensor(), &cache_);
    if (!found.ok()) return fail(found.status());
    const SceneWdf4D* w = found->wdf.get();
    if (found->tier == StoreTier::kComputed) {
      meta->mutable_cache()->set_misses(1);
    } else {
      meta->mutable_cache()->set_hits(1);
      meta->mutable_cache()->add_tiers(StoreTierName(found->tier));
    }
    const PhaseSpace4D& wdf = w->wdf;
    response->set_samples_x(wdf.xy.x.n);
    response->set_x_origin(wdf.xy.x.origin);
    response->set_x_pitch(wdf.xy.x.pitch);
    response->set_samples_y(wdf.xy.y.n);
    response->set_y_origin(wdf.xy.y.origin);
    response->set_y_pitch(wdf.xy.y.pitch);
    response->set_samples_u(wdf.uv.x.n);
    response->set_u_origin(wdf.uv.x.origin);
    response->set_u_pitch(wdf.uv.x.pitch);
    response->set_samples_v(wdf.uv.y.n);
    response->set_v_origin(wdf.uv.y.origin);
    response->set_v_pitch(wdf.uv.y.pitch);
    const std::string what = std::to_string(wdf.xy.x.n) + " x " + std::to_string(wdf.xy.y.n) +
                             " samples by " + std::to_string(wdf.uv.x.n) + " x " +
                             std::to_string(wdf.uv.y.n) + " directions";
    if (Status s = reply(request.picture() ? PhaseSpaceTiles(wdf, {.per_tile = true}) : Image(),
                         wdf.values, what);
        !s.ok()) {
      return fail(s);
    }
    meta->set_reason(
        std::string("the 4D WDF W(x, y, u, v) ") +
        (!request.at_sensor()      ? "just after the grating"
         : scene->elements.empty() ? "at the sensor (ANGULAR_SPECTRUM's field there, each cell's "
                                     "mean)"
                                   : "at the sensor behind the elements (their Collins "
                                     "integral's field there, each cell's mean)") +
        (w->source_parts > 1 ? ", its extended source's " + std::to_string(w->source_parts) +
                                   " coherent points' WDFs weighed"
                             : std::string()));
    meta->mutable_sampling()->set_grating_samples_x(wdf.xy.x.n);
    meta->mutable_sampling()->set_grating_pitch_x(wdf.xy.x.pitch);
    meta->mutable_sampling()->set_grating_samples_y(wdf.xy.y.n);
    meta->mutable_sampling()->set_grating_pitch_y(wdf.xy.y.pitch);
  } else {
    StatusOr<SceneWdf> w =
        ComputeSceneWdf(*scene, request.samples(), config_.limits, request.at_sensor());
    if (!w.ok()) return fail(w.status());
    const PhaseSpace2D& wdf = w->wdf;
    response->set_samples_x(wdf.x.n);
    response->set_x_origin(wdf.x.origin);
    response->set_x_pitch(wdf.x.pitch);
    response->set_samples_u(wdf.u.n);
    response->set_u_origin(wdf.u.origin);
    response->set_u_pitch(wdf.u.pitch);
    const std::string what = std::to_string(wdf.x.n) + " x " + std::to_string(wdf.u.n) + " samples";
    if (Status s = reply(request.picture() ? PhaseSpacePicture(wdf) : Image(), wdf.values, what);
        !s.ok()) {
      return fail(s);
    }
    meta->set_reason(std::string(w->x_factor ? "the WDF of the grating's x factor"
                                             : "t is not separable: the WDF of its y = 0 cut") +
                     (w->at_sensor
                          ? ", at the sensor after free space (x at its pixels; over u the "
                            "intensity there)"
                          : ", just after the grating"));
    meta->mutable_sampling()->set_grating_samples_x(wdf.x.n);
    meta->mutable_sampling()->set_grating_pitch_x(wdf.x.pitch);
  }
  if (!request.file_format().empty()) {
    // The file holds the values: the reply carries them once.
    StatusOr<std::string> file = WdfFile(*response, request.four_d(), request.file_format());
    if (!file.ok()) return fail(file.status());
    if (file->size() > kMaxUnaryBytes) {
      return fail(ResourceExhaustedError("the WDF's " + request.file_format() + " file is " +
                                         std::to_string(file->size()) +
                                         " bytes, over the 3.5 MiB a reply may carry: ask for "
                                         "fewer samples"));
    }
    response->set_file(*std::move(file));
    response->clear_values();
  }
  meta->set_request_id(call.request_id);
  meta->set_server_version(FRINGE_VERSION);
  meta->set_method(v1::WDF);
  meta->mutable_timings()->set_compute_seconds(Seconds(start));
  spdlog::info("[{}] ComputeWdf{} {}x{} in {:.3f}s via {}", call.request_id,
               request.four_d() ? " 4D" : "", response->samples_x(), response->samples_u(),
               Seconds(start), call.transport);
  return Finish("ComputeWdf", call, Seconds(start), OkStatus());
}

Status ServiceCore::GetCacheStats(Call& call, v1::CacheStats* response) {
  FRINGE_RETURN_IF_ERROR(Admit("GetCacheStats", call));
  CacheStatsToProto(cache_.Stats(), response);
  return Finish("GetCacheStats", call, 0, OkStatus());
}

Status ServiceCore::ClearCache(const v1::ClearCacheRequest& request, Call& call,
                               v1::CacheStats* response) {
  FRINGE_RETURN_IF_ERROR(Admit("ClearCache", call));
  cache_.Clear(request.memory(), request.disk(), request.redis());
  spdlog::info("cache cleared (memory: {}, disk: {}, redis: {}) via {}", request.memory(),
               request.disk(), request.redis(), call.transport);
  CacheStatsToProto(cache_.Stats(), response);
  return Finish("ClearCache", call, 0, OkStatus());
}

Status ServiceCore::GetServerInfo(Call& call, v1::ServerInfo* response) {
  FRINGE_RETURN_IF_ERROR(Admit("GetServerInfo", call));
  response->set_version(FRINGE_VERSION);
  v1::ServerLimits* l = response->mutable_limits();
  l->set_max_pixels(config_.limits.max_pixels);
  l->set_max_wavelengths(config_.limits.max_wavelengths);
  l->set_max_grating_samples(config_.limits.max_grating_samples);
  l->set_max_wdf_bytes(config_.limits.max_wdf_bytes);
  l->set_max_window_samples(config_.limits.max_window_samples);
  l->set_max_rays(config_.max_rays);
  l->set_max_concurrent_renders(config_.max_concurrent_renders);
  l->set_max_message_bytes(config_.max_message_bytes);
  l->set_max_sweep_planes(config_.max_sweep_planes);
  for (int i = 0; i < v1::Method_descriptor()->value_count(); ++i) {
    response->add_methods(static_cast<v1::Method>(v1::Method_descriptor()->value(i)->number()));
  }
  for (int i = 0; i < v1::Output_descriptor()->value_count(); ++i) {
    response->add_outputs(v1::Output_descriptor()->value(i)->name());
  }
  v1::CacheStats tiers;
  CacheStatsToProto(cache_.Stats(), &tiers);
  *response->mutable_cache_tiers() = tiers.tiers();
  response->set_tls(config_.tls);
  response->set_auth_required(config_.tokens.enabled());
  response->set_threads_per_render(ThreadsFor(config_.threads));
  response->set_http(config_.http);
  return Finish("GetServerInfo", call, 0, OkStatus());
}

}  // namespace fringe::server
