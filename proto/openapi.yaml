openapi: 3.0.3
info:
  title: sssd — remote skin rendering
  version: 0.1.0
  description: |
    HTTP side of sssd. Interactive sessions use the WebSocket at /ws (see protocol.md);
    this API serves the web client, single frames and operational endpoints.
    Render parameters follow render_params.schema.json (served at /api/params/schema).
    When sssd runs with --token (or SSS_TOKEN), /api/* and /metrics need
    "Authorization: Bearer <token>" (else 401); /healthz and the static files stay open.
    Every connection may also get 408 (request not in full within --request-timeout),
    429 (over --max-connections-per-ip), 431 (headers over --max-header-bytes) and
    413 (body over --max-body-bytes); the message names the flag.
security:
  - {}
  - bearer: []
servers:
  - url: http://127.0.0.1:8080
paths:
  /:
    get:
      summary: The web client (index.html from --web-root)
      responses:
        "200": { description: HTML, content: { text/html: {} } }
        "404": { $ref: "#/components/responses/Error" }
  /{file}:
    get:
      summary: Static files of the web client
      description: |
        Served from --web-root with their MIME type. Directories are never listed; "..",
        percent-encoded dots, backslashes, hidden names and absolute paths give 404.
      parameters:
        - { name: file, in: path, required: true, schema: { type: string } }
      responses:
        "200": { description: The file }
        "404": { $ref: "#/components/responses/Error" }
  /healthz:
    get:
      summary: Liveness and device
      responses:
        "200":
          description: The server is up
          content:
            application/json:
              schema:
                type: object
                required: [status, device, sessions]
                properties:
                  status: { type: string, enum: [ok] }
                  device: { type: string, description: Vulkan device name }
                  sessions: { type: integer, description: Open WebSocket sessions }
                  validation_messages:
                    type: integer
                    description: Vulkan validation messages seen (0 unless something is wrong)
  /api/params:
    get:
      summary: The default render parameters (every field)
      responses:
        "200":
          description: Defaults
          content:
            application/json:
              schema: { $ref: "render_params.schema.json" }
  /api/params/schema:
    get:
      summary: JSON Schema (draft 2020-12) of the render parameters
      responses:
        "200":
          description: The schema
          content: { application/schema+json: {} }
  /api/render:
    post:
      summary: Render one frame
      description: |
        Takes its turn on the shared renderer with the WebSocket sessions (round robin).
        At most --http-queue renders may wait; beyond that the answer is 503.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                params:
                  type: object
                  description: Merge patch applied to the defaults (render_params.schema.json)
                width: { type: integer, minimum: 16, default: 640, description: "up to --max-resolution" }
                height: { type: integer, minimum: 16, default: 360 }
                format: { type: string, enum: [jpeg, png], default: jpeg }
                quality: { type: integer, minimum: 1, maximum: 100, default: 85 }
                samples:
                  type: integer
                  minimum: 1
                  maximum: 64
                  default: 1
                  description: |
                    Jittered samples accumulated into the image (new sub-pixel jitter each,
                    docs/pipeline.md). 1 is one anti-aliased frame; the web client's Save PNG
                    asks for the session's stream.still_samples. Rendered one sample per turn on
                    the shared renderer; equal parameters and samples give equal bytes.
            example:
              params: { camera: { yaw: 30 }, debug: { view: final } }
              width: 1280
              height: 720
              format: jpeg
              quality: 90
              samples: 16
      responses:
        "200":
          description: The image
          headers:
            X-Render-Ms: { schema: { type: number } }
            X-Encode-Ms: { schema: { type: number } }
            X-Queue-Ms: { schema: { type: number } }
          content:
            image/jpeg: {}
            image/png: {}
        "400":
          description: |
            Bad JSON or parameters (the field is named: samples outside 1..64 names
            "samples"), or too_many_pixels: width x height over --max-pixels (the limit is named).
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "405": { $ref: "#/components/responses/Error" }
        "408": { $ref: "#/components/responses/Error" }
        "413": { $ref: "#/components/responses/Error" }
        "415": { $ref: "#/components/responses/Error" }
        "429": { $ref: "#/components/responses/Busy" }
        "431": { $ref: "#/components/responses/Error" }
        "500":
          description: render_failed, encode_failed or device_lost (sssd then exits with code 3)
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
        "503": { $ref: "#/components/responses/Busy" }
  /metrics:
    get:
      summary: Prometheus metrics
      description: |
        sssd_sessions, sssd_sessions_opened_total, sssd_sessions_rejected_total,
        sssd_sessions_stalled_total, sssd_connections, sssd_connections_rejected_total,
        sssd_access_denied_total, sssd_frames_rendered_total, sssd_frames_sent_total,
        sssd_frames_dropped_total, sssd_updates_coalesced_total, sssd_render_errors_total,
        sssd_protocol_errors_total, sssd_bytes_sent_total, sssd_render_queue_depth,
        sssd_validation_messages, sssd_render_seconds (histogram),
        sssd_encode_seconds (histogram), sssd_http_requests_total{route,status};
        refinement of resting stills: sssd_frames_refinement_total,
        sssd_refinement_samples_total, sssd_refinements_cancelled_total,
        sssd_converged_still_samples (histogram).
      responses:
        "200":
          description: Text exposition format 0.0.4
          content: { text/plain: {} }
        "401": { $ref: "#/components/responses/Unauthorized" }
  /ws:
    get:
      summary: WebSocket render session (protocol.md)
      description: |
        With --token, the token comes as "Authorization: Bearer", as the subprotocol
        sss.bearer.<token> (offered beside sss.v1, which the server then selects) or as
        ?token=. A browser Origin must be the Host itself, a --allow-origin entry or (by
        default) a localhost / 127.0.0.1 / [::1] origin.
      parameters:
        - { name: token, in: query, required: false, schema: { type: string } }
      responses:
        "101": { description: Switching protocols }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
        "426": { $ref: "#/components/responses/Error" }
        "503": { $ref: "#/components/responses/Busy" }
components:
  securitySchemes:
    bearer: { type: http, scheme: bearer, description: "--token / SSS_TOKEN" }
  schemas:
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message, field]
          properties:
            code:
              type: string
              description: |
                bad_json, unknown_field, wrong_type, not_finite, out_of_range, bad_enum,
                bad_value, not_found, method_not_allowed, body_too_large, header_too_large,
                unsupported_media_type, upgrade_required, render_queue_full,
                too_many_sessions, render_failed, bad_request, too_many_pixels,
                unauthorized, invalid_token, origin_not_allowed, request_timeout,
                too_many_connections, encode_failed, out_of_memory, device_lost
            message: { type: string, description: Names the field or limit }
            field: { type: string, description: "Dotted path (params.camera.fovy), or empty" }
  responses:
    Error:
      description: An error
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    Unauthorized:
      description: The server runs with --token and the request has no or a wrong token
      headers:
        WWW-Authenticate: { schema: { type: string }, description: 'Bearer realm="sssd"' }
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    Busy:
      description: |
        Render queue full, --max-sessions reached, out of memory (503), or too many
        connections from this address (429)
      headers:
        Retry-After: { schema: { type: integer }, description: Seconds }
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
