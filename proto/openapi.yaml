openapi: 3.1.0
info:
  title: nonobtuse remeshing service
  version: 0.1.0
  summary: Remeshes triangle meshes so that every angle is inside a bound (default [30°, 90°]).
  description: |
    Upload a glTF 2.0 mesh (.glb, .gltf with embedded buffers, optionally
    KHR_draco_mesh_compression) or a raw Draco .drc file; get back a remeshed glTF and a
    JSON quality report that proves the bound (angles before and after, distance to the
    input, timings).

    Jobs are asynchronous: `POST /v1/jobs` answers 202 with a job, which is polled with
    `GET /v1/jobs/{id}` until it has succeeded, failed or was cancelled. Small meshes can
    use the synchronous `POST /v1/remesh`.

    An upload is decoded and checked (size, declared triangle count, then the geometry)
    before the job is accepted, so bad input is a 4xx answer and never a failed job.
    Results are kept for a time to live (`expires_at`) within a cap on stored bytes.

    Every 4xx and 5xx answer has the body of `schemas/error.schema.json`:
    `{"error": {"code", "message", "job_id"?, "request_id"?, "retry_after_s"?}}` with a
    stable `code`. A full queue is a 503 with `Retry-After`; a 429 only means the
    per-client quota of active jobs was reached.

    When the server runs with `--api-key-file`, every `/v1` route needs
    `Authorization: Bearer KEY` (401 `unauthorized` otherwise, with `WWW-Authenticate`);
    `/healthz` and `/readyz` never do, and `/metrics` only when the server runs with
    `--metrics-auth`. Then a job belongs to the API key that created it, by the key's id
    (keys that share an id in the key file share their jobs): `GET /v1/jobs/{id}`, its
    `/result` and `/report`, and `DELETE /v1/jobs/{id}` with another key answer 404
    `job_not_found` with the same body as an unknown id, so that no answer tells which ids
    exist; the job is untouched. A key with role `operator` sees and deletes every job. The
    per-client quota (429) and `Idempotency-Key` count per key id. Keys rotate without a
    restart: a removed key is answered 401 from the next request on (a `POST /v1/remesh`
    still waiting for its job too), and its jobs run to their end, visible to operator keys
    alone. Without `--api-key-file` there are no owners
    and any client that knows a job's id may use it.

    The server also serves a browser page at `/` (its files under `/assets/`), which is not
    part of this contract: it is a client of the routes below like any other.

    The JSON Schemas referenced here are in `proto/schemas/` of the repository and are
    served at `/v1/schemas/{name}.schema.json`; they reference each other by their `$id`
    (`urn:nonobtuse:schema:NAME`).
  license:
    name: see the repository
servers:
  - url: http://127.0.0.1:8080
security:
  - {}
  - bearer: []
tags:
  - name: jobs
  - name: sync
  - name: operations

paths:
  /v1/jobs:
    post:
      tags: [jobs]
      operationId: createJob
      summary: Upload a mesh and queue a remeshing job
      description: |
        The body is the mesh itself (its format from `Content-Type`, or sniffed from its
        first bytes for `application/octet-stream` or no type), with the options as query
        parameters; or `multipart/form-data` with a `mesh` file part and an optional
        `options` part holding a JobOptions JSON object. With an `Idempotency-Key`, the
        same key and the same body (mesh and options) give the same job again (202, header
        `Idempotent-Replayed: true`); the same key with another body is a 409.
      parameters:
        - $ref: '#/components/parameters/Method'
        - $ref: '#/components/parameters/TargetFaces'
        - $ref: '#/components/parameters/TargetEdgeLength'
        - $ref: '#/components/parameters/MinAngle'
        - $ref: '#/components/parameters/MaxAngle'
        - $ref: '#/components/parameters/FeatureAngle'
        - $ref: '#/components/parameters/KeepSize'
        - $ref: '#/components/parameters/TimeBudget'
        - $ref: '#/components/parameters/Format'
        - $ref: '#/components/parameters/Draco'
        - $ref: '#/components/parameters/DracoBits'
        - $ref: '#/components/parameters/MeasureDistance'
        - $ref: '#/components/parameters/Repair'
        - $ref: '#/components/parameters/CallbackUrl'
        - name: Idempotency-Key
          in: header
          required: false
          schema: {type: string, minLength: 1, maxLength: 255}
      requestBody:
        $ref: '#/components/requestBodies/Mesh'
      responses:
        '202':
          description: Accepted and queued (or the job of an earlier request with the same Idempotency-Key).
          headers:
            Location:
              description: URL of the job
              schema: {type: string}
            Idempotent-Replayed:
              description: '"true" when this is the job of an earlier request'
              schema: {type: string}
          content:
            application/json:
              schema: {$ref: './schemas/job.schema.json'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '409': {$ref: '#/components/responses/Conflict'}
        '413': {$ref: '#/components/responses/TooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/BadInput'}
        '429': {$ref: '#/components/responses/TooManyRequests'}
        '500': {$ref: '#/components/responses/Internal'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /v1/jobs/{id}:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      operationId: getJob
      summary: Status, progress and stage of a job; its report once it has succeeded
      responses:
        '200':
          description: The job
          content:
            application/json:
              schema: {$ref: './schemas/job.schema.json'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '503': {$ref: '#/components/responses/Unavailable'}
    delete:
      tags: [jobs]
      operationId: cancelJob
      summary: Cancel a queued or running job, or delete a finished one
      description: |
        A queued job is cancelled at once. A running job is asked to stop (the remesher
        checks between passes); the answer waits up to a few seconds for it, then is 200
        with status `cancelled`, or 202 with `cancel_requested: true` if it is still
        stopping. Either way the input and any partial result are freed. A finished job
        (succeeded, failed, cancelled) is deleted with its result: 204, and later requests
        for it are 404.
      responses:
        '200':
          description: Cancelled
          content:
            application/json:
              schema: {$ref: './schemas/job.schema.json'}
        '202':
          description: Cancellation requested; the job is still stopping
          content:
            application/json:
              schema: {$ref: './schemas/job.schema.json'}
        '204':
          description: The finished job and its result were deleted
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /v1/jobs/{id}/result:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      operationId: getJobResult
      summary: The remeshed mesh
      description: |
        The stored result, in the encoding the job asked for (`format`, `draco`), with the
        report in `asset.extras.nonobtuse_report`. Asking for another encoding with
        `format` / `draco` / `draco_bits` transcodes the stored result (header
        `X-Nonobtuse-Transcoded: true`); the embedded report still describes the stored
        encoding.
      parameters:
        - $ref: '#/components/parameters/Format'
        - $ref: '#/components/parameters/Draco'
        - $ref: '#/components/parameters/DracoBits'
      responses:
        '200':
          description: The mesh
          content:
            model/gltf-binary:
              schema: {type: string, format: binary}
            model/gltf+json:
              schema: {type: string}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '503': {$ref: '#/components/responses/Unavailable'}
        '409': {$ref: '#/components/responses/Conflict'}
        '410': {$ref: '#/components/responses/Gone'}

  /v1/jobs/{id}/report:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      operationId: getJobReport
      summary: The quality report of a succeeded job (the same document as the CLI's --report)
      responses:
        '200':
          description: The report
          content:
            application/json:
              schema: {$ref: './schemas/run_report.schema.json'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '503': {$ref: '#/components/responses/Unavailable'}
        '409': {$ref: '#/components/responses/Conflict'}
        '410': {$ref: '#/components/responses/Gone'}

  /v1/remesh:
    post:
      tags: [sync]
      operationId: remeshSync
      summary: Remesh a small mesh and wait for the result
      description: |
        Same body and options as POST /v1/jobs (no callback_url, no Idempotency-Key). The job
        runs in the same queue and under the same time limit, and is not kept afterwards.
        Inputs above the synchronous triangle limit are a 413 `too_large_for_sync`: use
        /v1/jobs. With `Accept: application/json` the answer is the report; otherwise it is
        the mesh with the report in its asset extras.
      parameters:
        - $ref: '#/components/parameters/Method'
        - $ref: '#/components/parameters/TargetFaces'
        - $ref: '#/components/parameters/TargetEdgeLength'
        - $ref: '#/components/parameters/MinAngle'
        - $ref: '#/components/parameters/MaxAngle'
        - $ref: '#/components/parameters/FeatureAngle'
        - $ref: '#/components/parameters/KeepSize'
        - $ref: '#/components/parameters/TimeBudget'
        - $ref: '#/components/parameters/Format'
        - $ref: '#/components/parameters/Draco'
        - $ref: '#/components/parameters/DracoBits'
        - $ref: '#/components/parameters/MeasureDistance'
        - $ref: '#/components/parameters/Repair'
      requestBody:
        $ref: '#/components/requestBodies/Mesh'
      responses:
        '200':
          description: 'The remeshed mesh, or its report with `Accept: application/json`'
          headers:
            X-Nonobtuse-Job-Id:
              description: id of the (discarded) job, as in the server's log
              schema: {type: string}
          content:
            model/gltf-binary:
              schema: {type: string, format: binary}
            model/gltf+json:
              schema: {type: string}
            application/json:
              schema: {$ref: './schemas/run_report.schema.json'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '413': {$ref: '#/components/responses/TooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/BadInput'}
        '429': {$ref: '#/components/responses/TooManyRequests'}
        '500': {$ref: '#/components/responses/Internal'}
        '503': {$ref: '#/components/responses/Unavailable'}
        '504': {$ref: '#/components/responses/Timeout'}

  /v1/openapi.yaml:
    get:
      tags: [operations]
      operationId: getOpenApi
      summary: This document
      responses:
        '200':
          description: The OpenAPI document
          content:
            application/yaml:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Unauthorized'}

  /v1/schemas/{name}:
    get:
      tags: [operations]
      operationId: getSchema
      summary: One of the JSON Schemas this document references (e.g. job.schema.json)
      parameters:
        - name: name
          in: path
          required: true
          schema: {type: string, pattern: '^[a-z_]+\.schema\.json$'}
      responses:
        '200':
          description: The schema
          content:
            application/schema+json:
              schema: {type: object}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}

  /healthz:
    get:
      tags: [operations]
      operationId: health
      summary: Liveness; 200 while the process serves HTTP, also while draining
      security: [{}]
      responses:
        '200':
          description: Alive
          content:
            application/json:
              schema: {$ref: './schemas/health.schema.json'}

  /readyz:
    get:
      tags: [operations]
      operationId: ready
      summary: Readiness; 503 not_ready while draining after SIGTERM, or while the shared queue's Redis is unreachable
      security: [{}]
      responses:
        '200':
          description: Accepting jobs
          content:
            application/json:
              schema: {$ref: './schemas/health.schema.json'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /metrics:
    get:
      tags: [operations]
      operationId: metrics
      summary: Prometheus metrics (text exposition format 0.0.4)
      description: |
        Open by default. With `--metrics-auth` it needs a key of role `metrics` or
        `operator` (401 otherwise); with `--metrics-listen HOST:PORT` it is served on that
        address alone (and is a 404 here).

        nonobtuse_jobs (gauge, by state), nonobtuse_jobs_finished_total (by status),
        nonobtuse_queue_depth, nonobtuse_queue_capacity, nonobtuse_workers,
        nonobtuse_workers_busy, nonobtuse_job_duration_seconds (histogram),
        nonobtuse_job_queue_wait_seconds (histogram), nonobtuse_faces_processed_total,
        nonobtuse_rejects_total (by reason), nonobtuse_stored_bytes,
        nonobtuse_http_requests_total (by method and status class),
        nonobtuse_http_request_duration_seconds (histogram), nonobtuse_webhooks_total (by outcome),
        nonobtuse_draining. With API keys also, labelled by key id (`key_id`; beyond
        `--metrics-key-ids` distinct ids they share `key_id="_other"`):
        nonobtuse_key_jobs_submitted_total, nonobtuse_key_jobs_finished_total (and status),
        nonobtuse_key_rejects_total (and reason), nonobtuse_key_jobs_active,
        nonobtuse_key_job_access_denied_total; and nonobtuse_api_keys (by role),
        nonobtuse_api_key_reloads_total (by outcome).
      security:
        - {}
        - bearer: []
      responses:
        '200':
          description: Metrics
          content:
            text/plain:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Unauthorized'}

components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: |
        One of the keys of the server's --api-key-file (only when it is set). Each key has an
        id (logs, metrics and job ownership name keys by it, never in clear) and a role:
        `client` (its own jobs), `operator` (every job, and /metrics) or `metrics` (only
        /metrics, with --metrics-auth).

  parameters:
    JobId:
      name: id
      in: path
      required: true
      schema: {type: string, pattern: '^[0-9a-f]{32}$'}
    Method:
      name: method
      in: query
      schema: {type: string, default: local}
      description: remeshing method; GET /readyz lists the methods this server knows
    TargetFaces:
      name: target_faces
      in: query
      schema: {type: integer, minimum: 1}
    TargetEdgeLength:
      name: target_edge_length
      in: query
      schema: {type: number, exclusiveMinimum: 0}
    MinAngle:
      name: min_angle_deg
      in: query
      description: >-
        θmin. Each method has its own range, checked before the job is queued (400
        invalid_options naming the field): guaranteed at most 35, local below max_angle_deg.
      schema: {type: number, minimum: 0, maximum: 60, default: 30}
    MaxAngle:
      name: max_angle_deg
      in: query
      description: θmax; guaranteed at least 90 (its output stays at or below 90 whatever this allows).
      schema: {type: number, minimum: 60, maximum: 180, default: 90}
    FeatureAngle:
      name: feature_angle_deg
      in: query
      schema: {type: number, minimum: 0, maximum: 180, default: 60}
    KeepSize:
      name: keep_size
      in: query
      schema: {type: boolean, default: false}
    TimeBudget:
      name: time_budget_s
      in: query
      schema: {type: number, minimum: 0, default: 0}
    Format:
      name: format
      in: query
      schema: {type: string, enum: [glb, gltf], default: glb}
    Draco:
      name: draco
      in: query
      schema: {type: boolean, default: false}
    DracoBits:
      name: draco_bits
      in: query
      schema: {type: integer, minimum: 1, maximum: 30, default: 16}
    MeasureDistance:
      name: measure_distance
      in: query
      schema: {type: boolean, default: true}
    Repair:
      name: repair
      in: query
      description: make each unit an oriented 2-manifold first (report `repairs`); false refuses such input (422 unsupported)
      schema: {type: boolean, default: true}
    CallbackUrl:
      name: callback_url
      in: query
      schema: {type: string}
      description: completion webhook; its host must be on the server's --webhook-allow-hosts list. Not sent when the job's API key was removed before the job finished (its callback state is then `failed` with 0 attempts)

  requestBodies:
    Mesh:
      required: true
      content:
        model/gltf-binary:
          schema: {type: string, format: binary}
        model/gltf+json:
          schema: {type: string}
        application/x-draco:
          schema: {type: string, format: binary}
        application/octet-stream:
          schema: {type: string, format: binary}
          description: format sniffed from the first bytes
        multipart/form-data:
          schema:
            type: object
            required: [mesh]
            properties:
              mesh: {type: string, format: binary}
              options: {$ref: './schemas/job_options.schema.json'}
          encoding:
            options: {contentType: application/json}

  responses:
    BadRequest:
      description: bad_request, invalid_options, invalid_callback_url, webhook_not_allowed
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    Unauthorized:
      description: unauthorized (missing or unknown API key, or a key whose role may not use this route, such as a metrics key on /v1); has WWW-Authenticate
      headers:
        WWW-Authenticate:
          schema: {type: string}
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    NotFound:
      description: job_not_found (unknown, deleted or expired job, or a job of another API key, which answers the same), not_found
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    Conflict:
      description: not_ready (job still queued or running; has Retry-After), job_failed, job_cancelled, idempotency_conflict
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    Gone:
      description: result_gone (evicted to keep stored bytes under the cap)
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    TooLarge:
      description: payload_too_large (upload above --max-upload-bytes), too_large (declared triangles or buffers above the limits), too_large_for_sync
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    UnsupportedMediaType:
      description: unsupported_media_type (a Content-Type that is not a mesh), unknown_format (bytes of no known format)
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    BadInput:
      description: The mesh could not be used; code is the input error of core/io (truncated, bad_magic, malformed, out_of_range, unsupported, non_finite, empty, draco_decode_failed)
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    TooManyRequests:
      description: quota_exceeded (the API key, or without keys the client address, has --max-jobs-per-client queued or running jobs); has Retry-After
      headers:
        Retry-After:
          schema: {type: integer}
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    Internal:
      description: internal_error (names the job id; details only in the server's log)
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    Unavailable:
      description: queue_full, storage_full, shutting_down, not_ready, queue_unavailable (Redis unreachable with --queue redis://); has Retry-After
      headers:
        Retry-After:
          schema: {type: integer}
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
    Timeout:
      description: time_limit_exceeded (the job ran longer than the per-job limit)
      content:
        application/json:
          schema: {$ref: './schemas/error.schema.json'}
