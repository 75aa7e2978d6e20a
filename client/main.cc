// fringe: the thin command-line client of fringe-server (SCENE.md's command
// lines). It reads a scene as JSON, sends it, and writes what comes back.
//
// Exit codes (README.md): 0 ok; 2 usage; 3 the scene file cannot be read or
// parsed; 4 the server is unreachable; 5 the server refused the request
// (INVALID_ARGUMENT, FAILED_PRECONDITION, OUT_OF_RANGE, UNIMPLEMENTED); 6
// over a server limit (RESOURCE_EXHAUSTED); 7 deadline exceeded or
// cancelled; 8 any other server error, or a server file not whole or not as
// announced (DATA_LOSS); 9 the output cannot be written.
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

#include "channel.h"
#include "fringe/base/nearest_name.h"
#include "fringe/v1/fringe.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "output_path.h"
#include "json.h"
#include "load.h"
#include "scene_file.h"
#include "web_assets.h"

namespace {

namespace v1 = fringe::v1;

enum Exit {
  kOk = 0,
  kUsage = 2,
  kScene = 3,
  kUnreachable = 4,
  kRefused = 5,
  kLimit = 6,
  kTimeout = 7,
  kServer = 8,
  kOutput = 9
};

struct Common {
  fringe::client::ChannelConfig channel;
  std::string token_file;
  double timeout_s = 300;
  bool json = false;
};

int ExitFor(const grpc::Status& s) {
  switch (s.error_code()) {
    case grpc::StatusCode::OK:
      return kOk;
    case grpc::StatusCode::UNAVAILABLE:
      return kUnreachable;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::OUT_OF_RANGE:
    case grpc::StatusCode::UNIMPLEMENTED:
      return kRefused;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return kLimit;
    case grpc::StatusCode::DEADLINE_EXCEEDED:
    case grpc::StatusCode::CANCELLED:
      return kTimeout;
    default:
      return kServer;
  }
}

// gRPC's codes are the core's (status.h numbers them alike).
const char* CodeName(grpc::StatusCode c) {
  return fringe::StatusCodeName(static_cast<fringe::StatusCode>(static_cast<int>(c)));
}

int Fail(const grpc::Status& s, const Common& c) {
  std::cerr << "fringe: " << CodeName(s.error_code()) << ": " << s.error_message();
  if (s.error_code() == grpc::StatusCode::UNAVAILABLE) {
    std::cerr << " (is fringe-server running at " << c.channel.servers << "?)";
  }
  std::cerr << "\n";
  return ExitFor(s);
}

// The channel to the server(s); main checked that it can be made.
std::shared_ptr<grpc::Channel> ChannelOf(const Common& c) {
  return *fringe::client::MakeChannel(c.channel);
}

std::unique_ptr<v1::Renderer::Stub> Connect(const Common& c) {
  return v1::Renderer::NewStub(ChannelOf(c));
}

// Every call's deadline and bearer token.
void SetDeadline(grpc::ClientContext* ctx, const Common& c) {
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<long long>(c.timeout_s * 1000)));
  fringe::client::Authorize(c.channel, ctx);
}

// Reads and parses a scene file (with its image masks' PNG files); prints
// the reason and returns false if it cannot.
bool ReadScene(const std::string& path, v1::Scene* scene) {
  const fringe::Status read = fringe::client::ReadSceneFile(path, scene);
  if (!read.ok()) std::cerr << "fringe: " << read.message() << "\n";
  return read.ok();
}

// A progress bar on stderr, only when it is a terminal.
class ProgressBar {
 public:
  ProgressBar() : tty_(isatty(STDERR_FILENO) != 0) {}
  ~ProgressBar() { Done(); }
  void Show(const std::string& stage, double f) {
    if (!tty_) return;
    const int width = 30, filled = static_cast<int>(f * width + 0.5);
    // (\033[K: the rest of the line cleared, a longer stage's end included.)
    std::fprintf(stderr, "\r%-8s [%s%s] %3d%%\033[K", stage.c_str(),
                 std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(),
                 static_cast<int>(f * 100 + 0.5));
    shown_ = true;
  }
  void Done() {
    if (shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
  }

 private:
  bool tty_;
  bool shown_ = false;
};

// A number as JSON: every digit a double holds (null where not finite).
std::string JsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

// A string as JSON: quoted, with quotes, backslashes and control characters escaped.
std::string JsonString(const std::string& v) {
  std::string out = "\"";
  for (const unsigned char c : v) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
      out += escaped;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

// `message` as JSON with `members` (`"name": value, ...`) first: --json's
// metadata with the image's dimensions or the WDF's axes beside it, its
// own fields where they were.
std::string JsonWith(const std::string& members, const google::protobuf::Message& message) {
  const std::string json = v1::ToJson(message);
  const std::size_t open = json.find('{');
  if (open == std::string::npos) return json;
  const std::size_t next = json.find_first_not_of(" \n\t\r", open + 1);
  const bool empty = next == std::string::npos || json[next] == '}';
  return json.substr(0, open + 1) + "\n " + members + (empty ? "\n" : ",") + json.substr(open + 1);
}

void PrintWarnings(const v1::RenderMetadata& meta) {
  for (const auto& w : meta.warnings()) {
    std::cerr << "fringe: warning " << w.code() << ": " << w.message() << "\n";
  }
}

// Whether `out` can be written, before any request (a JPEG, a missing
// folder or a SPECTRAL PNG had been refused after the render).
bool OutputWritable(const std::string& out, bool spectral, const std::vector<std::string>& also) {
  const fringe::Status s = fringe::CheckOutputPath(out, spectral, also);
  if (!s.ok()) std::cerr << "fringe: " << s.message() << "\n";
  return s.ok();
}

// `bytes` to `out` through a temporary file renamed over it when whole;
// false (said) where it cannot.
bool WriteBytes(const std::string& out, std::string_view bytes) {
  if (const fringe::Status w = fringe::WriteFileAtomically(out, bytes); !w.ok()) {
    std::cerr << "fringe: " << w.message() << "\n";
    return false;
  }
  return true;
}

// Raw float32 (.f32: little-endian, row-major from the top row, channels
// interleaved: what the server sent, byte for byte; dims in --json).
bool WriteFloats(const std::string& out, const std::vector<float>& pixels) {
  return WriteBytes(out, std::string_view(reinterpret_cast<const char*>(pixels.data()),
                                          pixels.size() * sizeof(float)));
}

// One chunk of a server-made file into `file`; the exit code where it
// fails (said): the server's fault, or the output's.
int AddChunk(const v1::FileChunk& f, fringe::ReceivedFile* file) {
  const fringe::Status s = file->Add(f.offset(), f.data(), f.last(), f.size(), f.name());
  if (s.ok()) return kOk;
  std::cerr << "fringe: " << s.message() << "\n";
  return s.code() == fringe::StatusCode::kDataLoss ? kServer : kOutput;
}

// A server-made file renamed into place; the exit code. A server that sent
// none may predate fileFormat (it ignores the field): said, with its version.
int CommitFile(fringe::ReceivedFile* file, const std::string& server_version) {
  if (!file->started()) {
    std::cerr << "fringe: the server (version " << (server_version.empty() ? "?" : server_version)
              << ") sent no file: one before " << FRINGE_VERSION
              << " does not make them; write .f32, or upgrade it\n";
    return kServer;
  }
  const fringe::Status s = file->Commit();
  if (s.ok()) return kOk;
  std::cerr << "fringe: " << s.message() << "\n";
  return s.code() == fringe::StatusCode::kFailedPrecondition ? kServer : kOutput;
}

// A chunk's floats into `pixels` at its offset; false (said) for one outside them.
bool CopyChunk(const v1::ImageChunk& ch, std::vector<float>* pixels) {
  const std::size_t n = ch.data().size() / sizeof(float);
  if (ch.offset() < 0 || static_cast<std::size_t>(ch.offset()) + n > pixels->size()) {
    std::cerr << "fringe: the server sent a chunk outside the image\n";
    return false;
  }
  if (n > 0) std::memcpy(pixels->data() + ch.offset(), ch.data().data(), n * sizeof(float));
  return true;
}

int Render(const Common& c, const std::string& scene_path, const std::string& out) {
  v1::RenderRequest request;
  if (!ReadScene(scene_path, request.mutable_scene())) return kScene;
  std::vector<std::string> known = fringe::kImageExtensions;
  known.push_back(".f32");
  if (!OutputWritable(out, request.scene().output() == v1::SPECTRAL, known)) return kOutput;
  // An image file is made by the server (the CLI links no image library):
  // its bytes come instead of the floats.
  const bool floats = fringe::OutputExtension(out) == ".f32";
  if (!floats) {
    request.set_file_format(fringe::OutputExtension(out));
    request.set_omit_floats(true);
  }
  auto stub = Connect(c);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, c);
  auto reader = stub->Render(&ctx, request);
  v1::RenderResponse r;
  v1::RenderResult result;
  // Either way the bytes go to disk as they come (.f32: the float chunks,
  // in order, as one file of the size the result says), not through an
  // image-sized buffer.
  fringe::ReceivedFile file(out, "", floats ? std::numeric_limits<long long>::max()
                                            : fringe::kMaxReceivedFileBytes);
  ProgressBar bar;
  while (reader->Read(&r)) {
    if (r.has_progress()) {
      bar.Show(r.progress().stage(), r.progress().fraction());
    } else if (r.has_result()) {
      result = r.result();
    } else if (r.has_chunk() && floats) {
      const v1::ImageChunk& ch = r.chunk();
      const fringe::Status s =
          file.Add(ch.offset() * 4, ch.data(), ch.last(), result.info().float_count() * 4, "");
      if (!s.ok()) {
        std::cerr << "fringe: " << s.message() << "\n";
        return s.code() == fringe::StatusCode::kDataLoss ? kServer : kOutput;
      }
    } else if (r.has_file() && !floats) {
      if (const int rc = AddChunk(r.file(), &file); rc != kOk) return rc;
    }
  }
  bar.Done();
  const grpc::Status status = reader->Finish();
  if (!status.ok()) return Fail(status, c);
  if (const int rc = CommitFile(&file, result.metadata().server_version()); rc != kOk) return rc;
  const int width = result.info().width(), height = result.info().height();
  if (c.json) {
    std::string names;
    for (const std::string& n : result.info().channel_names())
      names += std::string(names.empty() ? "" : ", ") + JsonString(n);
    std::cout << JsonWith("\"width\": " + std::to_string(width) +
                              ", \"height\": " + std::to_string(height) +
                              ", \"channels\": " + std::to_string(result.info().channels()) +
                              ", \"channelNames\": [" + names + "]",
                          result.metadata());
  }
  PrintWarnings(result.metadata());
  std::cerr << "fringe: wrote " << out << " (" << width << "x" << height << ", "
            << v1::Method_Name(result.metadata().method()) << ")\n";
  return kOk;
}

// "first:last:count" (count 1: "first").
bool ParseRange(const std::string& flag, const std::string& text, v1::SweepAxis* axis) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ':');) parts.push_back(part);
  try {
    std::size_t used = 0;
    auto number = [&](const std::string& t) {
      const double v = std::stod(t, &used);
      if (used != t.size()) throw std::invalid_argument(t);
      return v;
    };
    if (parts.size() == 1) {
      axis->set_first(number(parts[0]));
      axis->set_last(axis->first());
      axis->set_count(1);
      return true;
    }
    if (parts.size() == 3) {
      axis->set_first(number(parts[0]));
      axis->set_last(number(parts[1]));
      const double n = number(parts[2]);
      if (n != std::floor(n) || n < -2e9 || n > 2e9) throw std::invalid_argument(parts[2]);
      axis->set_count(static_cast<int>(n));
      return true;
    }
  } catch (const std::exception&) {
  }
  std::cerr << "fringe: " << flag << " takes FIRST:LAST:COUNT (e.g. 1e-3:20e-3:256), got '" << text
            << "'\n";
  return false;
}

// A sweep: a line scene's planes as one carpet image (a row a plane), a
// 2D scene's as a multi-subimage EXR, or PNGs in a folder (OUT ending in /).
int Sweep(const Common& c, const std::string& path, const std::string& out,
          const std::vector<std::pair<std::string, std::string>>& ranges, bool plan_only) {
  v1::SweepRequest request;
  if (const fringe::Status read = fringe::client::ReadSweepFile(path, &request); !read.ok()) {
    std::cerr << "fringe: " << read.message() << "\n";
    return kScene;
  }
  int given = 0;
  for (const auto& [flag, text] : ranges) {
    if (text.empty()) continue;
    ++given;
    v1::SweepAxis* axis = request.mutable_axis();
    axis->set_parameter(flag == "--distance"   ? v1::DISTANCE
                        : flag == "--angle-x"  ? v1::ANGLE_X
                        : flag == "--source-x" ? v1::SOURCE_X
                                               : v1::WAVELENGTH);
    if (!ParseRange(flag, text, axis)) return kUsage;
  }
  if (given > 1) {
    std::cerr << "fringe: sweep one parameter at a time: give one of --distance, --angle-x, "
                 "--source-x, --wavelength\n";
    return kUsage;
  }
  if (given == 0 && !request.has_axis()) {
    std::cerr << "fringe: what to sweep: give --distance, --angle-x, --source-x or --wavelength "
                 "FIRST:LAST:COUNT, or a sweep file with \"axis\"\n";
    return kUsage;
  }
  if (plan_only) {
    // The dry run: the sweep's method, why, what is shared, the predicted time.
    request.set_plan_only(true);
    auto stub = Connect(c);
    grpc::ClientContext ctx;
    SetDeadline(&ctx, c);
    auto reader = stub->RenderSweep(&ctx, request);
    v1::SweepResponse r;
    v1::SweepInfo info;
    while (reader->Read(&r)) {
      if (r.has_info()) info = r.info();
    }
    const grpc::Status status = reader->Finish();
    if (!status.ok()) return Fail(status, c);
    if (c.json) {
      std::cout << v1::ToJson(info);
    } else {
      std::cout << info.axis().count() << " planes of " << info.field() << " from "
                << info.axis().first() << " to " << info.axis().last() << " " << info.unit()
                << "\nmethod: " << v1::Method_Name(info.method()) << "\nwhy: " << info.reason()
                << "\nshared: " << info.reuse() << "\npredicted: " << info.predicted_seconds()
                << " s single-threaded\n";
    }
    return kOk;
  }
  const bool folder = !out.empty() && out.back() == '/';
  const bool line = request.scene().sensor().pixels_y() <= 1;
  const bool spectral = request.scene().output() == v1::SPECTRAL;
  if (folder) {
    std::error_code ec;
    if (!std::filesystem::is_directory(out, ec) && !std::filesystem::create_directories(out, ec)) {
      std::cerr << "fringe: cannot make the folder " << out << ": " << ec.message() << "\n";
      return kOutput;
    }
    if (spectral) {
      std::cerr << "fringe: a folder of PNGs cannot hold a SPECTRAL sweep: write OUT.exr\n";
      return kOutput;
    }
  } else {
    std::vector<std::string> known =
        line ? fringe::kImageExtensions : std::vector<std::string>{".exr"};
    if (line) known.push_back(".f32");
    if (!OutputWritable(out, spectral, known)) {
      if (!line) std::cerr << "fringe: (a 2D sweep writes OUT.exr, a stack, or OUT/, PNGs)\n";
      return kOutput;
    }
  }
  // Image files are made by the server (the CLI links no image library):
  // a carpet or stack after the planes, or in a folder a PNG after each
  // plane. A line sweep's .f32 is the planes' floats, row after row.
  const bool floats = !folder && fringe::OutputExtension(out) == ".f32";
  if (!floats) {
    request.set_file_format(folder ? "/" : fringe::OutputExtension(out));
    request.set_omit_floats(true);
  }
  auto stub = Connect(c);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, c);
  auto reader = stub->RenderSweep(&ctx, request);
  v1::SweepResponse r;
  v1::SweepInfo info;
  v1::SweepPlane plane;
  v1::SweepSummary summary;
  std::vector<float> pixels, carpet;
  // The sweep's one file, or in a folder each plane's, named by the plane
  // it follows (the server's name must be that name).
  std::optional<fringe::ReceivedFile> file;
  if (!floats && !folder) file.emplace(out);
  int planes = 0, plane_files = 0;
  std::string server_version;
  ProgressBar bar;
  while (reader->Read(&r)) {
    if (r.has_progress()) {
      bar.Show(r.progress().stage(), r.progress().fraction());
    } else if (r.has_info()) {
      info = r.info();
      if (c.json) std::cout << v1::ToJson(info);
    } else if (r.has_plane()) {
      if (floats && planes > 0) carpet.insert(carpet.end(), pixels.begin(), pixels.end());
      if (folder && planes > plane_files) {
        std::cerr << "fringe: the server sent no file for plane " << plane.index() << "\n";
        return kServer;
      }
      plane = r.plane();
      server_version = plane.metadata().server_version();
      pixels.assign(static_cast<std::size_t>(plane.info().float_count()), 0.0f);
      PrintWarnings(plane.metadata());
      ++planes;
      if (folder) {
        const std::string name = fringe::SweepPlaneName(plane.index());
        file.emplace(out + name, name);
      }
    } else if (r.has_chunk()) {
      if (!CopyChunk(r.chunk(), &pixels)) return kServer;
    } else if (r.has_file()) {
      if (!file) {
        std::cerr << "fringe: the server sent a file where none was asked for\n";
        return kServer;
      }
      if (const int rc = AddChunk(r.file(), &*file); rc != kOk) return rc;
      if (folder && file->whole()) {
        if (const int rc = CommitFile(&*file, server_version); rc != kOk) return rc;
        ++plane_files;
        file.reset();
      }
    } else if (r.has_summary()) {
      summary = r.summary();
    }
  }
  if (floats && planes > 0) carpet.insert(carpet.end(), pixels.begin(), pixels.end());
  bar.Done();
  const grpc::Status status = reader->Finish();
  if (!status.ok()) return Fail(status, c);
  if (floats) {
    if (!WriteFloats(out, carpet)) return kOutput;
  } else if (folder) {
    if (plane_files != planes) {
      std::cerr << "fringe: the server sent " << plane_files << " plane files for " << planes
                << " planes" << (planes > 0 ? " (version " + server_version + ")" : "") << "\n";
      return kServer;
    }
  } else if (const int rc = CommitFile(&*file, server_version); rc != kOk) {
    return rc;
  }
  if (c.json) std::cout << v1::ToJson(summary);
  std::cerr << "fringe: wrote " << out << " (" << planes << " planes of " << info.field() << ", "
            << v1::Method_Name(info.method()) << ", " << summary.timings().compute_seconds()
            << " s)\n";
  return kOk;
}

// CSV, or with a .bin extension: "FRAYS1\0\0", uint64 count, then the six
// columns as float64 arrays (little-endian) in the CSV's order.
int Rays(const Common& c, const std::string& scene_path, const std::string& out, long long count,
         unsigned long long seed, double tolerance) {
  v1::RaysRequest request;
  if (!ReadScene(scene_path, request.mutable_scene())) return kScene;
  if (!OutputWritable(out, false, {".csv", ".bin"})) return kOutput;
  request.set_count(count);
  request.set_seed(seed);
  request.set_tolerance(tolerance);
  auto stub = Connect(c);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, c);
  auto reader = stub->RenderRays(&ctx, request);
  const bool binary = fringe::OutputExtension(out) == ".bin";
  // Written to OUT.part as the batches arrive (the client holds one batch),
  // renamed over OUT only when the whole stream came: a refused or broken
  // request leaves the user's OUT as it was.
  const std::string part = out + ".part";
  std::ofstream f(part, binary ? std::ios::binary : std::ios::out);
  if (!f) {
    std::cerr << "fringe: cannot write " << part << ": " << std::strerror(errno) << "\n";
    return kOutput;
  }
  const auto give_up = [&](int rc) {
    f.close();
    std::remove(part.c_str());
    return rc;
  };
  // The binary form's columns go to their places (the head says how many
  // rays come).
  v1::RaysResponse r;
  v1::RenderMetadata meta;
  std::uint64_t n = 0, expected = 0;
  bool over = false;
  if (!binary) f << "x,y,dirX,dirY,wavelength,weight\n";
  while (reader->Read(&r)) {
    if (r.has_metadata()) {
      meta = r.metadata();
      expected = static_cast<std::uint64_t>(meta.ray_count());
      // How many, how much, and why, before writing them (issue 20: 4.6 M
      // rays, a 256 MB CSV, had been written without a word).
      const double bytes = static_cast<double>(expected) * (binary ? 48.0 : 56.0);
      std::fprintf(stderr, "fringe: %llu rays, about %.3g MB of %s: %s\n",
                   static_cast<unsigned long long>(expected), bytes / 1e6,
                   binary ? "binary" : "CSV",
                   count > 0 ? "as --count asked"
                             : "as many as binning them on the scene's sensor needs for the "
                               "tolerance (--count N for exactly N, --tolerance to loosen)");
      if (binary) {
        f.write("FRAYS1\0\0", 8);
        f.write(reinterpret_cast<const char*>(&expected), 8);
      }
    }
    if (!r.has_batch()) continue;
    const v1::RayBatch& b = r.batch();
    const auto size = static_cast<std::uint64_t>(b.x_size());
    if (n + size > expected) {  // more than announced: stop the stream, refuse it below
      over = true;
      ctx.TryCancel();
      break;
    }
    if (binary) {
      int column = 0;
      for (const auto* col :
           {&b.x(), &b.y(), &b.dir_x(), &b.dir_y(), &b.wavelength(), &b.weight()}) {
        f.seekp(static_cast<std::streamoff>(16 + 8 * (column++ * expected + n)));
        f.write(reinterpret_cast<const char*>(col->data()), static_cast<std::streamsize>(size * 8));
      }
    } else {
      char line[256];
      for (int i = 0; i < b.x_size(); ++i) {
        std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", b.x(i), b.y(i),
                      b.dir_x(i), b.dir_y(i), b.wavelength(i), b.weight(i));
        f << line;
      }
    }
    n += size;
  }
  const grpc::Status status = reader->Finish();
  if (over || (status.ok() && n != expected)) {
    std::cerr << "fringe: the server announced " << expected << " rays and sent "
              << (over ? "more" : std::to_string(n)) << "\n";
    return give_up(kOutput);
  }
  if (!status.ok()) {
    give_up(0);
    return Fail(status, c);
  }
  f.close();
  if (!f || std::rename(part.c_str(), out.c_str()) != 0) {
    std::cerr << "fringe: cannot write " << out << ": " << std::strerror(errno) << "\n";
    std::remove(part.c_str());
    return kOutput;
  }
  PrintWarnings(meta);
  if (c.json) std::cout << v1::ToJson(meta);
  std::cerr << "fringe: wrote " << n << " rays to " << out << "\n";
  return kOk;
}

int Wdf(const Common& c, const std::string& scene_path, const std::string& out, int samples,
        bool four_d, int samples_y, bool at_sensor) {
  v1::WdfRequest request;
  if (!ReadScene(scene_path, request.mutable_scene())) return kScene;
  if (!OutputWritable(out, false, fringe::kImageExtensions)) return kOutput;
  request.set_samples(samples);
  request.set_four_d(four_d);
  request.set_samples_y(samples_y);
  request.set_at_sensor(at_sensor);
  // The picture is the server's PNG; EXR and TIFF files it makes too.
  const bool png = fringe::OutputExtension(out) == ".png";
  request.set_picture(png);
  if (!png) request.set_file_format(fringe::OutputExtension(out));
  auto stub = Connect(c);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, c);
  v1::WdfResponse response;
  const grpc::Status status = stub->ComputeWdf(&ctx, request, &response);
  if (!status.ok()) return Fail(status, c);
  if ((png ? response.png() : response.file()).empty()) {
    std::cerr << "fringe: the server's WDF reply holds no " << fringe::OutputExtension(out)
              << " file\n";
    return kServer;
  }
  if (!WriteBytes(out, png ? response.png() : response.file())) return kOutput;
  if (c.json) {
    std::string axes = "\"samplesX\": " + std::to_string(response.samples_x()) +
                       ", \"xOrigin\": " + JsonNumber(response.x_origin()) +
                       ", \"xPitch\": " + JsonNumber(response.x_pitch()) +
                       ", \"samplesU\": " + std::to_string(response.samples_u()) +
                       ", \"uOrigin\": " + JsonNumber(response.u_origin()) +
                       ", \"uPitch\": " + JsonNumber(response.u_pitch());
    if (four_d) {
      axes += ", \"samplesY\": " + std::to_string(response.samples_y()) +
              ", \"yOrigin\": " + JsonNumber(response.y_origin()) +
              ", \"yPitch\": " + JsonNumber(response.y_pitch()) +
              ", \"samplesV\": " + std::to_string(response.samples_v()) +
              ", \"vOrigin\": " + JsonNumber(response.v_origin()) +
              ", \"vPitch\": " + JsonNumber(response.v_pitch());
    }
    std::cout << JsonWith(axes, response.metadata());
  }
  std::cerr << "fringe: wrote " << out << " (";
  if (four_d) {
    std::cerr << response.samples_x() << " x " << response.samples_y() << " samples by "
              << response.samples_u() << " x " << response.samples_v() << " directions, 4D)\n";
  } else {
    std::cerr << response.samples_x() << " x " << response.samples_u() << " phase-space samples)\n";
  }
  return kOk;
}

// The render's plan without rendering: a summary on stdout (the whole
// plan as JSON with --json).
int Plan(const Common& c, const std::string& scene_path) {
  v1::PlanRequest request;
  if (!ReadScene(scene_path, request.mutable_scene())) return kScene;
  auto stub = Connect(c);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, c);
  v1::RenderPlan plan;
  const grpc::Status status = stub->Plan(&ctx, request, &plan);
  if (!status.ok()) return Fail(status, c);
  if (c.json) {
    std::cout << v1::ToJson(plan, true);
    return kOk;
  }
  const v1::RenderMetadata& m = plan.choice();
  std::printf("%s, %s: %s\n", v1::Method_Name(m.method()).c_str(), m.dimension().c_str(),
              m.reason().c_str());
  std::printf("  dimension: %s\n", m.dimension_reason().c_str());
  std::printf("  image %d x %d x %d; Fresnel number %.4g, steepest angle %.3g deg\n", plan.width(),
              plan.height(), plan.channels(), m.fresnel_number(), m.max_angle() * 180 / M_PI);
  std::printf("  wavelengths %d of %d rendered%s%s\n", m.sampling().wavelengths_rendered(),
              m.sampling().wavelengths(), m.sampling().wavelength_reason().empty() ? "" : ": ",
              m.sampling().wavelength_reason().c_str());
  for (const v1::PlannedPass& p : plan.passes()) {
    std::printf(
        "  pass: %s by %s at samplingFactor %g, grating %d x %d, %d wavelength(s), %d "
        "source part(s): %.3g s, %.3g MB\n",
        p.what().c_str(), v1::Method_Name(p.method()).c_str(), p.sampling_factor(),
        p.grating_samples_x(), p.grating_samples_y(), p.wavelengths(), p.coherent_components(),
        p.predicted_seconds(), p.memory_bytes() / 1e6);
  }
  std::printf("  predicted %.3g s (at most %.3g s) on %d thread(s), %.3g MB\n",
              plan.predicted_seconds(), plan.predicted_max_seconds(), plan.threads(),
              plan.memory_bytes() / 1e6);
  std::printf("  error budget %.3g (predicted parts %.3g):\n", plan.error_budget_total(),
              plan.predicted_error());
  for (const v1::ErrorPart& e : plan.error_budget()) {
    std::printf("    %-24s %s%.3g  %s\n", e.part().c_str(), e.measured() ? "<= " : "", e.estimate(),
                e.basis().c_str());
  }
  if (plan.decisions() == 0 && request.scene().method() != v1::AUTO) {
    std::printf("  no method choice to make (method as requested)\n");
  } else {
    std::printf("  %d method choice(s) made, which the render takes\n", plan.decisions());
  }
  for (const std::string& check : plan.checks()) std::printf("  check: %s\n", check.c_str());
  PrintWarnings(m);
  std::fprintf(stderr, "fringe: planned in %.1f ms\n", plan.planning_seconds() * 1e3);
  return kOk;
}

int Cache(const Common& c, bool clear) {
  auto stub = Connect(c);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, c);
  v1::CacheStats stats;
  grpc::Status status;
  if (clear) {
    v1::ClearCacheRequest request;
    request.set_memory(true);
    request.set_disk(true);
    status = stub->ClearCache(&ctx, request, &stats);
  } else {
    status = stub->GetCacheStats(&ctx, v1::CacheStatsRequest(), &stats);
  }
  if (!status.ok()) return Fail(status, c);
  std::cout << v1::ToJson(stats, true);
  return kOk;
}

// The server's version, limits, methods, cache tiers and access (JSON).
int Info(const Common& c) {
  auto stub = Connect(c);
  grpc::ClientContext ctx;
  SetDeadline(&ctx, c);
  v1::ServerInfo info;
  const grpc::Status status = stub->GetServerInfo(&ctx, v1::CacheStatsRequest(), &info);
  if (!status.ok()) return Fail(status, c);
  std::cout << v1::ToJson(info, true);
  return kOk;
}

// grpc.health.v1 Check of the Renderer service, then of the cache tiers'
// own entries where the server has them (the disk tier off, redis down):
// exit 0 only when the Renderer is SERVING (a tier down is reported, and
// served through).
int Health(const Common& c) {
  auto stub = grpc::health::v1::Health::NewStub(ChannelOf(c));
  const auto check = [&](const std::string& service,
                         grpc::health::v1::HealthCheckResponse* response) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx, c);
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    return stub->Check(&ctx, request, response);
  };
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = check("fringe.v1.Renderer", &response);
  if (!status.ok()) return Fail(status, c);
  const auto name = [](const grpc::health::v1::HealthCheckResponse& r) {
    return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(r.status());
  };
  std::string json = "{\"status\": " + JsonString(name(response)) +
                     ", \"server\": " + JsonString(c.channel.servers);
  std::string text = name(response) + " " + c.channel.servers;
  std::string tiers;
  for (const auto& [tier, service] :
       {std::pair<std::string, std::string>{"disk", "fringe.cache.disk"},
        {"redis", "fringe.cache.redis"}}) {
    grpc::health::v1::HealthCheckResponse r;
    if (!check(service, &r).ok()) continue;  // NOT_FOUND: the server has no such tier
    json += ", " + JsonString(tier) + ": " + JsonString(name(r));
    tiers += (tiers.empty() ? "" : ", ") + tier + " tier " + name(r);
  }
  if (c.json) {
    std::cout << json << "}\n";
  } else {
    std::cout << text << (tiers.empty() ? "" : " (" + tiers + ")") << "\n";
  }
  return response.status() == grpc::health::v1::HealthCheckResponse::SERVING ? kOk : kServer;
}

// The example scenes compiled into the CLI (examples/*.json, the ones the
// HTTP port serves at /examples): listed with their descriptions, or one
// printed, or written to OUT.json (through a temporary file).
int Examples(const std::string& name, const std::string& out) {
  const auto scenes = fringe::server::ExampleScenes();
  if (name.empty()) {
    for (const fringe::server::WebAsset& e : scenes) {
      v1::Scene scene;
      const std::string parsed = v1::ParseJson(std::string(e.body), &scene);
      std::printf("%-34s %s\n", e.path, parsed.empty() ? scene.description().c_str() : "");
    }
    std::fprintf(stderr, "fringe: %zu examples; fringe examples NAME [-o FILE.json] gives one\n",
                 scenes.size());
    return kOk;
  }
  const std::string want =
      name.size() > 5 && name.ends_with(".json") ? name.substr(0, name.size() - 5) : name;
  std::vector<std::string> names;
  for (const fringe::server::WebAsset& e : scenes) {
    names.emplace_back(e.path);
    if (want != e.path) continue;
    if (out.empty()) {
      std::cout << e.body;
      return kOk;
    }
    if (!OutputWritable(out, false, {".json"})) return kOutput;
    return WriteBytes(out, std::string_view(e.body.data(), e.body.size())) ? kOk : kOutput;
  }
  std::cerr << "fringe: no example \"" << name << "\"" << fringe::DidYouMean(want, names)
            << " (fringe examples lists them)\n";
  return kUsage;
}

// The first word on the command line that is neither an option nor an
// option's value, where it names no command: what to tell the user (the
// nearest command, and all of them). Empty where the line names one.
std::string UnknownCommand(int argc, char** argv, CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") return "";
    if (word.rfind('-', 0) == 0) {
      // An option's value follows it unless given as --name=value.
      // An option the top level does not know: CLI11 says so.
      const CLI::Option* o = app.get_option_no_throw(word.substr(0, word.find('=')));
      if (o == nullptr) return "";
      if (word.find('=') == std::string::npos && o->get_items_expected_min() > 0) ++i;
      continue;
    }
    if (std::find(names.begin(), names.end(), word) != names.end()) return "";
    std::string all;
    for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
    return "fringe: unknown command \"" + word + "\"" + fringe::DidYouMean(word, names) +
           " (commands: " + all + "; fringe --help)\n";
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fringe: render diffraction and interference through a fringe-server"};
  app.set_version_flag("--version", std::string(FRINGE_VERSION));
  app.require_subcommand(1);
  Common c;
  const char* env = std::getenv("FRINGE_SERVER");
  c.channel.servers = env != nullptr && *env != '\0' ? env : "localhost:50051";
  app.add_option("--server", c.channel.servers,
                 "HOST:PORT of fringe-server, or several comma-separated (replicas: "
                 "round-robin, UNAVAILABLE retried) (default $FRINGE_SERVER, else "
                 "localhost:50051)");
  app.add_flag("--tls", c.channel.tls, "connect over TLS (the system's roots)");
  app.add_option("--tls-ca", c.channel.tls_ca, "connect over TLS trusting this PEM root");
  app.add_option("--tls-server-name", c.channel.tls_server_name,
                 "the name to check in the server's certificate");
  app.add_option("--token-file", c.token_file,
                 "a file holding the bearer token (default $FRINGE_TOKEN)");
  app.add_option("--max-attempts", c.channel.max_attempts,
                 "attempts per call on UNAVAILABLE (1: no retry)")
      ->capture_default_str();
  app.add_option("--timeout", c.timeout_s, "seconds before giving up")->capture_default_str();
  app.add_flag("--json", c.json, "print the response metadata as JSON on stdout");

  std::string scene, out;
  long long count = 0;
  unsigned long long seed = 1;
  int samples = 0;
  auto* render =
      app.add_subcommand("render", "render a scene to an image (.exr .tif .png, or raw .f32)");
  render->add_option("scene", scene, "scene JSON (SCENE.md)")->required();
  render->add_option("-o,--output", out, "OUT.exr | OUT.tif | OUT.png | OUT.f32")->required();
  auto* sweep = app.add_subcommand(
      "sweep",
      "one scene over many planes: a line's carpet (.exr .tif .png .f32, a row a plane), a 2D "
      "scene's stack (.exr subimages, or OUT/ for PNGs)");
  sweep->add_option("scene", scene, "scene JSON, or a sweep file {\"scene\", \"axis\"}")
      ->required();
  bool sweep_plan = false;
  auto* sweep_out =
      sweep->add_option("-o,--output", out, "OUT.exr | OUT.tif | OUT.png | OUT.f32 | OUT/");
  sweep->add_flag("--plan", sweep_plan,
                  "the sweep's plan without rendering: its method, why, what is shared, the "
                  "predicted time");
  std::vector<std::pair<std::string, std::string>> ranges = {
      {"--distance", ""}, {"--angle-x", ""}, {"--source-x", ""}, {"--wavelength", ""}};
  sweep->add_option("--distance", ranges[0].second, "FIRST:LAST:COUNT of scene.distance (m)");
  sweep->add_option("--angle-x", ranges[1].second,
                    "FIRST:LAST:COUNT of source.planeWave.angleX (rad)");
  sweep->add_option("--source-x", ranges[2].second, "FIRST:LAST:COUNT of source.pointSource.x (m)");
  sweep->add_option("--wavelength", ranges[3].second,
                    "FIRST:LAST:COUNT, one wavelength a plane (m)");
  auto* plan = app.add_subcommand(
      "plan", "the render's plan without rendering: method, grids, time, memory, error budget");
  plan->add_option("scene", scene, "scene JSON (SCENE.md)")->required();
  auto* rays = app.add_subcommand("rays", "sample the scene's rays (.csv, or .bin)");
  rays->add_option("scene", scene, "scene JSON")->required();
  rays->add_option("-o,--output", out, "OUT.csv | OUT.bin")->required();
  rays->add_option("--count", count,
                   "exactly this many rays, drawn by |W| (0: as many as the tolerance needs)");
  rays->add_option("--seed", seed, "random seed for --count")->capture_default_str();
  double ray_tolerance = 0;
  rays->add_option("--tolerance", ray_tolerance,
                   "with no --count: as many rays as binning on the sensor needs for this "
                   "relative error (0: the scene's tolerance)");
  auto* wdf = app.add_subcommand("wdf", "the grating's phase-space picture (.png) or data (.exr)");
  wdf->add_option("scene", scene, "scene JSON")->required();
  wdf->add_option("-o,--output", out, "OUT.png | OUT.exr | OUT.tif")->required();
  wdf->add_option("--samples", samples, "grating samples along x (0: chosen; 4D: 24)");
  bool four_d = false;
  int samples_y = 0;
  wdf->add_flag(
      "--4d", four_d,
      "the 4D WDF W(x, y, u, v): PNG tiles of (u, v) per (x, y) sample (the paper's "
      "Figure 7), or the array as EXR tiles with its axes as attributes (TIFF drops them)");
  wdf->add_option("--samples-y", samples_y, "4D: grating samples along y (0: as --samples)");
  bool at_sensor = false;
  wdf->add_flag(
      "--at-sensor", at_sensor,
      "the WDF at the sensor plane, after free space or elements (the paper's Figure 3b-c), x at "
      "the sensor's pixels (with --4d: cells over the sensor)");
  auto* cache = app.add_subcommand("cache", "the server's WDF cache: stats, or clear");
  std::string action = "stats";
  cache->add_option("action", action, "stats | clear")
      ->check(CLI::IsMember({"stats", "clear"}))
      ->capture_default_str();
  auto* health = app.add_subcommand("health", "check that the server is serving");
  auto* examples = app.add_subcommand(
      "examples", "the shipped example scenes: list them, print one, or write one to a file");
  std::string example;
  examples->add_option("name", example, "an example's name (as listed; .json optional)");
  examples->add_option("-o,--output", out, "write it to OUT.json instead of printing it");
  auto* info = app.add_subcommand(
      "info",
      "the server's version, limits, methods, cache tiers, and whether TLS and tokens are on");
  auto* bench = app.add_subcommand(
      "bench", "load: many concurrent clients render a mix of scenes for a bounded time");
  std::vector<std::string> bench_scenes;
  fringe::client::LoadConfig load;
  bench->add_option("scenes", bench_scenes, "scene JSON files, taken in turn")->required();
  bench->add_option("--clients", load.clients, "concurrent clients")->capture_default_str();
  bench->add_option("--seconds", load.seconds, "how long to keep sending")->capture_default_str();
  for (auto* sub : {render, sweep, plan, rays, wdf, cache, health, info, bench}) {
    sub->add_option("--server", c.channel.servers, "HOST:PORT[,HOST:PORT...] of fringe-server");
    sub->add_option("--timeout", c.timeout_s, "seconds before giving up");
    sub->add_flag("--json", c.json, "print the response metadata as JSON on stdout");
  }
  if (const std::string unknown = UnknownCommand(argc, argv, app); !unknown.empty()) {
    std::cerr << unknown;
    return kUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kOk : kUsage;
  }
  if (*examples) return Examples(example, out);  // needs no server, token or channel
  if (!(c.timeout_s > 0)) {
    std::cerr << "fringe: --timeout must be > 0\n";
    return kUsage;
  }
  if (!c.token_file.empty()) {
    std::ifstream in(c.token_file);
    if (!std::getline(in, c.channel.token)) {
      std::cerr << "fringe: --token-file " << c.token_file << " cannot be read\n";
      return kUsage;
    }
    while (!c.channel.token.empty() &&
           std::isspace(static_cast<unsigned char>(c.channel.token.back()))) {
      c.channel.token.pop_back();
    }
  } else if (const char* token = std::getenv("FRINGE_TOKEN"); token != nullptr) {
    c.channel.token = token;
  }
  if (const auto channel = fringe::client::MakeChannel(c.channel); !channel.ok()) {
    std::cerr << "fringe: " << channel.status().message() << "\n";
    return channel.status().code() == fringe::StatusCode::kUnavailable ? kUnreachable : kUsage;
  }
  if (*render) return Render(c, scene, out);
  if (*sweep) {
    if (!sweep_plan && sweep_out->count() == 0) {
      std::cerr << "fringe: sweep needs -o OUT (or --plan)\n";
      return kUsage;
    }
    return Sweep(c, scene, out, ranges, sweep_plan);
  }
  if (*plan) return Plan(c, scene);
  if (*rays) return Rays(c, scene, out, count, seed, ray_tolerance);
  if (*wdf) return Wdf(c, scene, out, samples, four_d, samples_y, at_sensor);
  if (*cache) return Cache(c, action == "clear");
  if (*health) return Health(c);
  if (*info) return Info(c);
  if (*bench) {
    if (load.clients < 1 || load.clients > 1024 || !(load.seconds > 0) || load.seconds > 86400) {
      std::cerr << "fringe: bench needs --clients 1..1024 and --seconds in (0, 86400]\n";
      return kUsage;
    }
    for (const std::string& path : bench_scenes) {
      if (!ReadScene(path, &load.scenes.emplace_back())) return kScene;
    }
    load.call_timeout_s = c.timeout_s;
    const fringe::client::LoadReport report = fringe::client::RunLoad(
        load, ChannelOf(c),
        [&c](grpc::ClientContext* ctx) { fringe::client::Authorize(c.channel, ctx); });
    std::cout << report.ToJson();
    if (report.unexpected() > 0) {
      std::cerr << "fringe: bench: " << report.unexpected()
                << " call(s) ended in errors other than RESOURCE_EXHAUSTED / UNAVAILABLE\n";
      return kServer;
    }
    return report.outcomes.count("OK") ? kOk : kServer;
  }
  return kUsage;
}
