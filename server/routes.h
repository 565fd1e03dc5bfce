// HTTP handlers of the API in proto/openapi.yaml, plus the cross-cutting
// parts: API-key auth, CORS, request ids, JSON request logs, and the one error
// shape of proto/schemas/error.schema.json for every 4xx/5xx.
#pragma once

#include "service.h"

#include <httplib.h>

namespace nonobtuse::server {

// The API (and /metrics, unless --metrics-listen moves it) on the main listener.
void install_routes(httplib::Server& http, Service& service);
// The --metrics-listen listener: GET /metrics only; anything else is a 404.
void install_metrics_routes(httplib::Server& http, Service& service);

}  // namespace nonobtuse::server
