// HTTP handlers of the API in proto/openapi.yaml, plus the cross-cutting
// parts: API-key auth, CORS, request ids, JSON request logs, and the one error
// shape of proto/schemas/error.schema.json for every 4xx/5xx.
#pragma once

#include "service.h"

#include <httplib.h>

namespace nonobtuse::server {

void install_routes(httplib::Server& http, Service& service);

}  // namespace nonobtuse::server
