#include "routes.h"

#include "api_error.h"
#include "embedded_files.h"
#include "jobs/webhook.h"
#include "log.h"
#include "report_json.h"
#include "upload.h"
#include "util.h"

#include <algorithm>
#include <regex>

namespace nonobtuse::server {

namespace {

using json = nlohmann::ordered_json;
using httplib::Request;
using httplib::Response;

constexpr const char* kJson = "application/json";
const char* const kJobPath = R"(/v1/jobs/([^/]+))";

// Per-request state shared by the pre-routing handler, the handler and the
// logger; httplib runs all three on one thread for a given request.
struct RequestContext {
  SteadyClock::time_point started{};
  std::string request_id;
  std::string job_id;
  Requester who;  // the request's API key (empty id without keys)
};
thread_local RequestContext t_request;

const char* media_type(MeshFormat f) {
  return f == MeshFormat::kGltf ? "model/gltf+json" : "model/gltf-binary";
}

void send_json(Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace) + "\n", kJson);
}

void send_error(Response& res, const ApiError& e) {
  json detail = {{"code", e.code}, {"message", std::string(e.what())}};
  if (!e.job_id.empty()) detail["job_id"] = e.job_id;
  if (!t_request.request_id.empty()) detail["request_id"] = t_request.request_id;
  if (e.retry_after_s > 0) {
    detail["retry_after_s"] = e.retry_after_s;
    res.set_header("Retry-After", std::to_string(e.retry_after_s));
  }
  if (e.status == 401) res.set_header("WWW-Authenticate", "Bearer realm=\"nonobtuse\"");
  send_json(res, e.status, {{"error", detail}});
}

// Runs a handler and turns whatever it throws into the error shape; internals
// (exception texts) go to the log, never to the client.
template <typename Fn>
httplib::Server::Handler guarded(Fn fn) {
  return [fn](const Request& req, Response& res) {
    try {
      fn(req, res);
    } catch (const ApiError& e) {
      send_error(res, e);
    } catch (const std::bad_alloc&) {
      log_event("error", "handler_error",
                {{"request_id", t_request.request_id}, {"what", "std::bad_alloc"}});
      send_error(res, ApiError(503, "storage_full", "the server ran out of memory for this request",
                               t_request.job_id, 5));
    } catch (const std::exception& e) {
      log_event("error", "handler_error",
                {{"request_id", t_request.request_id}, {"path", req.path}, {"what", e.what()}});
      send_error(
          res, ApiError(500, "internal_error",
                        "internal error (request " + t_request.request_id + ")", t_request.job_id));
    }
  };
}

bool valid_request_id(const std::string& id) {
  return !id.empty() && id.size() <= 64 && std::all_of(id.begin(), id.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '-' || c == '_' || c == '.';
  });
}

std::multimap<std::string, std::string> query(const Request& req) {
  return {req.params.begin(), req.params.end()};
}

struct Upload {
  std::string_view bytes;
  MeshFormat format;
  JobSpec spec;
  std::string digest;  // mesh bytes + canonical options: the same upload gives the same digest
};

Upload read_upload(const Request& req, const Service& service) {
  Upload up;
  if (req.is_multipart_form_data()) {
    if (!req.params.empty())
      throw ApiError(
          400, "invalid_options",
          "with multipart/form-data, give the options as the 'options' part, not in the query");
    const auto mesh = req.files.find("mesh");
    if (mesh == req.files.end())
      throw ApiError(400, "bad_request", "the multipart body has no 'mesh' part");
    for (const auto& [name, part] : req.files) {
      if (name != "mesh" && name != "options")
        throw ApiError(400, "bad_request",
                       "unexpected multipart part '" + name + "' (mesh, options)");
    }
    up.bytes = mesh->second.content;
    up.format = upload_format(mesh->second.content_type, mesh->second.filename, up.bytes);
    const auto options = req.files.find("options");
    up.spec = options == req.files.end() ? parse_job_options({})
                                         : parse_job_options_json(options->second.content);
  } else {
    up.bytes = req.body;
    up.format = upload_format(req.get_header_value("Content-Type"), "", up.bytes);
    up.spec = parse_job_options(query(req));
  }
  const Config& config = service.config();
  if (!up.spec.callback_url.empty()) {
    const auto url = parse_callback_url(up.spec.callback_url);
    if (!url || !callback_allowed(*url, config.webhook_allow_hosts)) {
      throw ApiError(400, "webhook_not_allowed",
                     "callback_url host '" + (url ? url->host : std::string()) +
                         "' is not on this server's webhook allow-list");
    }
  }
  if (config.enable_test_hooks) {
    if (req.has_header("X-Nonobtuse-Test-Delay-Ms")) {
      try {
        up.spec.test.delay_ms =
            std::clamp(std::stoi(req.get_header_value("X-Nonobtuse-Test-Delay-Ms")), 0, 600'000);
      } catch (const std::exception&) {
        throw ApiError(400, "bad_request", "X-Nonobtuse-Test-Delay-Ms must be an integer");
      }
    }
    up.spec.test.fail = req.has_header("X-Nonobtuse-Test-Fail");
  }
  const JobOptions& o = up.spec.options;
  const json canonical = {{"remesh", nonobtuse::to_json(o.remesh)},
                          {"format", static_cast<int>(o.write.format)},
                          {"draco", o.write.draco},
                          {"draco_bits", o.write.draco_position_bits},
                          {"distance", o.measure_distance},
                          {"repair", o.repair},
                          {"callback", up.spec.callback_url},
                          {"test", {up.spec.test.delay_ms, up.spec.test.fail}}};
  Sha256 digest;
  digest.update(up.bytes);
  digest.update(std::string_view("\0", 1));
  digest.update(canonical.dump());
  up.digest = digest.hex_digest();
  return up;
}

// The quota and idempotency scope: the key id with API keys, else the address.
std::string client_of(const Request& req, const Service& service) {
  if (service.keys().enabled()) return "key:" + t_request.who.key_id;
  return "addr:" + req.remote_addr;
}

// The key authenticated at routing may have been removed by a reload since: a
// sync request outlives many, and a removed key loses every answer at once.
void require_key_still_valid(const Request& req, const Service& service) {
  if (!service.keys().enabled()) return;
  const auto now = service.keys().authenticate(req.get_header_value("Authorization"));
  if (!now || now->key_id != t_request.who.key_id || now->role == KeyRole::kMetrics)
    throw ApiError(401, "unauthorized", "the API key was removed while the job ran");
}

// A job of this request's key (or any, for an operator key), else 404 job_not_found.
std::shared_ptr<Job> find_job(Service& service, const std::string& id) {
  auto job = service.find(id, t_request.who);
  t_request.job_id = job->id;
  return job;
}

std::string allowed_origin(const Request& req, const Config& config) {
  const std::string origin = req.get_header_value("Origin");
  if (origin.empty() || config.cors_origins.empty()) return {};
  for (const std::string& o : config.cors_origins) {
    if (o == "*") return "*";
    if (o == origin) return origin;
  }
  return {};
}

struct Route {
  std::regex pattern;
  std::string allow;
};

const std::vector<Route>& known_routes() {
  static const std::vector<Route> routes = {
      {std::regex("/v1/jobs"), "POST, OPTIONS"},
      {std::regex(kJobPath), "GET, DELETE, OPTIONS"},
      {std::regex(R"(/v1/jobs/[^/]+/(result|report))"), "GET, OPTIONS"},
      {std::regex("/v1/remesh"), "POST, OPTIONS"},
      {std::regex("/v1/openapi.yaml"), "GET, OPTIONS"},
      {std::regex(R"(/v1/schemas/[^/]+)"), "GET, OPTIONS"},
      {std::regex("/healthz"), "GET"},
      {std::regex("/readyz"), "GET"},
      {std::regex("/metrics"), "GET"},
      {std::regex("/"), "GET"},
      {std::regex("/assets/.*"), "GET"},
  };
  return routes;
}

// Errors that httplib itself produces (no route, body too large, bad request
// line) arrive here with an empty body and get the common shape.
ApiError implicit_error(const Request& req, Response& res, const Config& config) {
  if (res.status == 404 || res.status == 400) {
    // httplib answers 404 for a known path with another method, and 400 for a
    // method it has no handler for at all (PUT, PATCH): both are a 405 here.
    for (const Route& r : known_routes()) {
      if (std::regex_match(req.path, r.pattern)) {
        if (r.allow.find(req.method) != std::string::npos) break;
        res.set_header("Allow", r.allow);
        return ApiError(
            405, "method_not_allowed",
            req.method + " is not allowed on " + req.path + " (allowed: " + r.allow + ")");
      }
    }
  }
  const std::string type = req.get_header_value("Content-Type");
  switch (res.status) {
    case 404:
      return ApiError(404, "not_found", "no such endpoint: " + req.method + " " + req.path);
    case 413:
      // httplib caps form-encoded bodies at 8 KiB before any handler runs; such a
      // body is never a mesh, so say that rather than "too large".
      if (type.rfind("application/x-www-form-urlencoded", 0) == 0) {
        return ApiError(415, "unsupported_media_type",
                        "Content-Type application/x-www-form-urlencoded is not a mesh (use "
                        "model/gltf-binary, model/gltf+json, application/x-draco, "
                        "application/octet-stream or multipart/form-data)");
      }
      return ApiError(413, "payload_too_large",
                      "the request body exceeds the upload limit of " +
                          std::to_string(config.max_upload_bytes) + " bytes");
    case 414:
      return ApiError(414, "bad_request", "the request URI is too long");
    case 408:
      return ApiError(408, "bad_request", "the request took too long to arrive");
    default:
      if (res.status >= 500) return ApiError(res.status, "internal_error", "internal error");
      return ApiError(res.status, "bad_request", "the request could not be read");
  }
}

void submit_handler(Service& service, const Request& req, Response& res) {
  Upload up = read_upload(req, service);
  const Config& config = service.config();
  MeshDocument doc = decode_upload(
      up.bytes, up.format,
      {.max_triangles = config.max_triangles, .max_buffer_bytes = config.max_upload_bytes});
  const std::string key = req.get_header_value("Idempotency-Key");
  if (key.size() > 255)
    throw ApiError(400, "bad_request", "Idempotency-Key is longer than 255 characters");
  auto submitted =
      service.submit(std::move(doc), up.bytes.size(), std::move(up.spec), t_request.who,
                     client_of(req, service), key, up.digest, false, up.bytes);
  t_request.job_id = submitted.job->id;
  res.set_header("Location", "/v1/jobs/" + submitted.job->id);
  if (submitted.replayed) res.set_header("Idempotent-Replayed", "true");
  send_json(res, 202, to_json(*submitted.job));
}

void sync_handler(Service& service, const Request& req, Response& res) {
  Upload up = read_upload(req, service);
  if (!up.spec.callback_url.empty())
    throw ApiError(400, "invalid_options", "callback_url is only for POST /v1/jobs");
  const Config& config = service.config();
  const uint64_t limit = std::min(config.max_triangles, config.sync_max_triangles);
  MeshDocument doc;
  try {
    doc = decode_upload(up.bytes, up.format,
                        {.max_triangles = limit, .max_buffer_bytes = config.max_upload_bytes});
  } catch (const ApiError& e) {
    if (e.code == "too_large" && config.sync_max_triangles < config.max_triangles) {
      throw ApiError(413, "too_large_for_sync",
                     std::string(e.what()) + "; POST /v1/remesh takes up to " +
                         std::to_string(config.sync_max_triangles) +
                         " triangles, use POST /v1/jobs for larger meshes");
    }
    throw;
  }
  const WriteOptions write = up.spec.options.write;
  auto job = service
                 .submit(std::move(doc), up.bytes.size(), std::move(up.spec), t_request.who,
                         client_of(req, service), "", up.digest, true)
                 .job;
  t_request.job_id = job->id;
  struct Forget {  // a sync job is never listed: drop it however this handler ends
    Service& s;
    std::string id;
    ~Forget() { s.forget(id); }
  } forget{service, job->id};
  const auto wait = std::chrono::duration<double>(2 * config.job_time_limit_s + 5);
  if (!service.wait_finished(
          job, SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(wait))) {
    service.cancel(job, std::chrono::milliseconds(0));
    throw ApiError(504, "time_limit_exceeded", "the job did not finish in time", job->id);
  }
  require_key_still_valid(req, service);
  res.set_header("X-Nonobtuse-Job-Id", job->id);
  JobStatus status;
  std::optional<JobError> error;
  {
    std::lock_guard lock(job->mutex);
    status = job->status;
    error = job->error;
  }
  if (status == JobStatus::kSucceeded) {
    if (req.get_header_value("Accept").find("application/json") != std::string::npos) {
      res.status = 200;
      res.set_content(*service.report_text(job), kJson);
    } else {
      const auto r = service.result(job, write);
      res.status = 200;
      res.set_content(*r.bytes, media_type(r.format));
    }
    return;
  }
  const std::string code = error ? error->code : "internal_error";
  const std::string message = error ? error->message : "the job did not succeed";
  if (code == "time_limit_exceeded") throw ApiError(504, code, message, job->id);
  if (code == "internal_error") throw ApiError(500, code, message, job->id);
  if (status == JobStatus::kCancelled) throw ApiError(503, "shutting_down", message, job->id, 5);
  throw ApiError(422, code, message, job->id);
}

// Pre-routing (request id, CORS, API-key check), the error and exception
// handlers and the request log: the same on the API and the metrics listener.
void install_common(httplib::Server& http, Service& service, bool is_api_listener) {
  const Config& config = service.config();

  http.set_pre_routing_handler([&service, &config, is_api_listener](const Request& req,
                                                                    Response& res) {
    t_request = RequestContext{SteadyClock::now(), {}, {}, {}};
    const std::string given = req.get_header_value("X-Request-Id");
    t_request.request_id = valid_request_id(given) ? given : random_request_id();
    res.set_header("X-Request-Id", t_request.request_id);
    if (!is_api_listener) return httplib::Server::HandlerResponse::Unhandled;
    if (const std::string origin = allowed_origin(req, config); !origin.empty()) {
      res.set_header("Access-Control-Allow-Origin", origin);
      if (origin != "*") res.set_header("Vary", "Origin");
      res.set_header("Access-Control-Expose-Headers",
                     "Location, Retry-After, X-Request-Id, X-Nonobtuse-Job-Id, "
                     "X-Nonobtuse-Transcoded, Idempotent-Replayed");
    }
    if (req.method == "OPTIONS") return httplib::Server::HandlerResponse::Unhandled;
    const bool is_api = req.path == "/v1" || req.path.rfind("/v1/", 0) == 0;
    if (is_api && service.keys().enabled()) {
      const auto who = service.keys().authenticate(req.get_header_value("Authorization"));
      if (who && who->role != KeyRole::kMetrics) {
        t_request.who = *who;
        return httplib::Server::HandlerResponse::Unhandled;
      }
      // Answered before the body is read, so an unauthenticated upload costs nothing.
      res.set_header("Connection", "close");
      send_error(res, ApiError(401, "unauthorized",
                               who ? "this API key is for /metrics only"
                               : req.has_header("Authorization")
                                   ? "the API key is not valid"
                                   : "this server needs an API key: Authorization: Bearer KEY"));
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  http.set_error_handler(
      httplib::Server::HandlerWithResponse([&config](const Request& req, Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        const ApiError e = implicit_error(req, res, config);
        send_error(res, e);
        return httplib::Server::HandlerResponse::Handled;
      }));

  http.set_exception_handler([](const Request& req, Response& res, std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    log_event("error", "handler_error", {{"path", req.path}, {"what", what}});
    send_error(res, ApiError(500, "internal_error", "internal error"));
  });

  http.set_logger([&service](const Request& req, const Response& res) {
    const bool timed = t_request.started != SteadyClock::time_point{};
    const double ms =
        timed ? std::chrono::duration<double, std::milli>(SteadyClock::now() - t_request.started)
                    .count()
              : 0;
    service.metrics().add("nonobtuse_http_requests_total",
                          {{"method", req.method}, {"code", std::to_string(res.status)}});
    if (timed) service.metrics().observe("nonobtuse_http_request_duration_seconds", ms / 1000);
    if (service.config().log_requests) {
      json fields = {{"method", req.method},         {"path", req.path},
                     {"status", res.status},         {"bytes_in", req.body.size()},
                     {"bytes_out", res.body.size()}, {"remote", req.remote_addr}};
      if (timed) fields["duration_ms"] = std::round(ms * 1000) / 1000;
      const std::string rid = res.get_header_value("X-Request-Id");
      if (!rid.empty()) fields["request_id"] = rid;
      if (!t_request.job_id.empty()) fields["job_id"] = t_request.job_id;
      if (!t_request.who.key_id.empty()) fields["key_id"] = t_request.who.key_id;
      log_event("info", "request", std::move(fields));
    }
    t_request = RequestContext{};
  });
}

void add_metrics_route(httplib::Server& http, Service& service) {
  http.Get("/metrics", guarded([&service](const Request& req, Response& res) {
             if (service.config().metrics_auth) {
               const auto who = service.keys().authenticate(req.get_header_value("Authorization"));
               if (!who || who->role == KeyRole::kClient) {
                 throw ApiError(401, "unauthorized",
                                who ? "this API key may not read /metrics"
                                    : "/metrics needs a key with role=metrics or role=operator");
               }
               t_request.who = *who;
             }
             res.status = 200;
             res.set_content(service.metrics().render(),
                             "text/plain; version=0.0.4; charset=utf-8");
           }));
}

}  // namespace

void install_routes(httplib::Server& http, Service& service) {
  const Config& config = service.config();
  install_common(http, service, true);

  http.Options(R"(/v1/.*)", [&config](const Request& req, Response& res) {
    res.status = 204;
    if (!allowed_origin(req, config).empty()) {
      res.set_header("Access-Control-Allow-Methods", "GET, POST, DELETE, OPTIONS");
      res.set_header("Access-Control-Allow-Headers",
                     "Authorization, Content-Type, Idempotency-Key, X-Request-Id");
      res.set_header("Access-Control-Max-Age", "600");
    }
    res.set_header("Allow", "GET, POST, DELETE, OPTIONS");
  });

  http.Post("/v1/jobs", guarded([&service](const Request& req, Response& res) {
              submit_handler(service, req, res);
            }));
  http.Post("/v1/remesh", guarded([&service](const Request& req, Response& res) {
              sync_handler(service, req, res);
            }));

  http.Get(kJobPath, guarded([&service](const Request& req, Response& res) {
             const auto job = find_job(service, req.matches[1]);
             send_json(res, 200, to_json(*job));
           }));
  http.Delete(kJobPath, guarded([&service](const Request& req, Response& res) {
                const auto job = find_job(service, req.matches[1]);
                switch (service.cancel(job, std::chrono::seconds(5))) {
                  case Service::Cancel::kDeleted:
                    res.status = 204;
                    return;
                  case Service::Cancel::kCancelled:
                    send_json(res, 200, to_json(*job));
                    return;
                  case Service::Cancel::kStopping:
                    send_json(res, 202, to_json(*job));
                    return;
                }
              }));
  // The job is looked up before the query is read: another key's job is a 404
  // whatever the query says, like an unknown one.
  http.Get(R"(/v1/jobs/([^/]+)/result)", guarded([&service](const Request& req, Response& res) {
             const auto job = find_job(service, req.matches[1]);
             const WriteOptions wanted = parse_result_options(query(req), job->spec.options.write);
             const auto r = service.result(job, wanted);
             res.status = 200;
             if (r.transcoded) res.set_header("X-Nonobtuse-Transcoded", "true");
             res.set_header("Content-Disposition",
                            "attachment; filename=\"" + job->id +
                                (r.format == MeshFormat::kGltf ? ".gltf\"" : ".glb\""));
             res.set_content(*r.bytes, media_type(r.format));
           }));
  http.Get(R"(/v1/jobs/([^/]+)/report)", guarded([&service](const Request& req, Response& res) {
             const auto job = find_job(service, req.matches[1]);
             res.status = 200;
             res.set_content(*service.report_text(job), kJson);
           }));

  http.Get("/v1/openapi.yaml", guarded([](const Request&, Response& res) {
             res.status = 200;
             res.set_content(std::string(embedded_file("openapi.yaml")->bytes), "application/yaml");
           }));
  http.Get(R"(/v1/schemas/([^/]+))", guarded([](const Request& req, Response& res) {
             const std::string name = req.matches[1];
             const auto* file = embedded_file("schemas/" + name);
             if (!file) throw ApiError(404, "not_found", "no schema '" + name + "'");
             res.status = 200;
             res.set_content(std::string(file->bytes), "application/schema+json");
           }));

  http.Get("/healthz", guarded([&service](const Request&, Response& res) {
             send_json(res, 200, service.health(false));
           }));
  http.Get("/readyz", guarded([&service](const Request&, Response& res) {
             if (const auto why = service.not_ready())
               throw ApiError(503, "not_ready", *why, {}, 5);
             send_json(res, 200, service.health(true));
           }));
  if (config.metrics_listen.empty()) add_metrics_route(http, service);
}

void install_metrics_routes(httplib::Server& http, Service& service) {
  install_common(http, service, false);
  add_metrics_route(http, service);
}

}  // namespace nonobtuse::server
