openapi: 3.1.0
info:
  title: elbow-effort
  description: |-
    How much force each elbow muscle must develop to hold a load at the wrist at a given elbow angle (isometric), from finite-element sweeps and the paper's fits (Eq. 4, Eq. 12).

    Conventions: angles are apertures in degrees (180 = fully extended, 44 = strongly flexed); `load` is the external vertical wrist load in N, downward for flexors and upward for extensors; the forearm's own weight is added by the model unless `include_forearm=false`. Errors are RFC 9457 `application/problem+json`.
  license:
    name: MIT OR Apache-2.0
  version: 0.1.0
paths:
  /capacity:
    get:
      tags:
      - effort
      summary: The largest load at an angle
      description: |-
        The largest external wrist load in N at this angle for which the muscle's effort stays
        within the limit (default: its Fmax). Exact: the effort is affine in the load at a fixed
        angle (Eq. 8), so the answer solves a + b·L = limit. When even no load is within the limit
        (the forearm's own weight), `max_load_n` is 0 with `feasible: false` and a `reason`.
      operationId: get_capacity
      parameters:
      - name: muscle
        in: query
        description: |-
          Muscle id, alias, or group (`flexors`, `extensors`, `all`: the smallest capacity of its
          members, and which member sets it).
        required: true
        schema:
          $ref: '#/components/schemas/MuscleName'
      - name: angle
        in: query
        description: |-
          Aperture angle in degrees (180 = fully extended). Exactly one of `angle` and
          `flexion_deg` (enforced by the server).
        required: false
        schema:
          type: number
          format: double
          maximum: 180
          minimum: 0
        example: 94.0
      - name: flexion_deg
        in: query
        description: 'The angle as OpenSim''s flexion `r_elbow_flex` in degrees (0 = extended): 180 − aperture.'
        required: false
        schema:
          type: number
          format: double
          maximum: 180
          minimum: 0
      - name: max_effort
        in: query
        description: 'The effort limit in N; default: each muscle''s Fmax (`max_utilization=1`).'
        required: false
        schema:
          type: number
          format: double
          maximum: 100000
          exclusiveMinimum: 0
        example: 200.0
      - name: max_utilization
        in: query
        description: The limit as a fraction of each muscle's own Fmax, in (0, 1]; default 1.
        required: false
        schema:
          type: number
          format: double
          maximum: 1
          exclusiveMinimum: 0
      - name: dataset
        in: query
        description: 'Dataset id (see `/datasets`); default: the best one loaded (`fe`, else `paper`).'
        required: false
        schema:
          type: string
          minLength: 1
        example: paper
      - name: method
        in: query
        description: |-
          `curve` (Eq. 4 scaled by W/150, Eq. 8) or `surface` (Eq. 12); default `curve`. `fe` is
          refused here (422): this route does not root-find on the FE yet.
        required: false
        schema:
          type: string
          description: How an effort is evaluated.
          enum:
          - curve
          - surface
          - fe
      - name: include_forearm
        in: query
        description: Add the forearm's own weight (Eq. 10–11); default true.
        required: false
        schema:
          type: boolean
      - name: extrapolate
        in: query
        description: Allow an angle outside the dataset's range; default false.
        required: false
        schema:
          type: boolean
      - name: sharing
        in: query
        description: |-
          How the moment is shared among the group's muscles: `fe` (the FE rod forces of the
          dataset's sweep, the paper's method), `rigid` (the paper's rods on rigid bones: F_i =
          k_i·r_i·M / Σ k_j·r_j²) or `static_optimization` (OpenSim's criterion: minimise Σ
          (F_i/Fmax_i)² with 0 ≤ F_i ≤ Fmax_i, solved exactly). `rigid` and `static_optimization` are
          computed from the dataset's model geometry at the angle itself (422 on `paper`, which has
          none).
        required: false
        schema:
          type: string
          description: How a group's muscles share the moment.
          enum:
          - fe
          - rigid
          - static_optimization
      - name: without
        in: query
        description: |-
          Muscles left out of the sharing: comma-separated ids or aliases (`without=brachioradialis`
          is OpenSim's arm26 muscle set). They are omitted from a group's answers; asking for one of
          them alone is a 422. Only with `sharing=rigid` or `static_optimization` (422 with `fe`).
        required: false
        schema:
          type: string
        example: brachioradialis
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: The largest load within the limit
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=60`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/CapacityAnswer'
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=60`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
        '400':
          description: A parameter is missing, repeated, unknown or malformed; not exactly one of `angle`/`flexion_deg`, or both `max_effort` and `max_utilization`
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown muscle or dataset, or a muscle the dataset has no data for; `valid` lists the ids
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Angle outside the dataset's range (without extrapolate), or a limit out of its range
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'No dataset loaded yet, or (`method=fe`) the dataset''s FE model is being condensed: retry after `Retry-After` seconds'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /datasets:
    get:
      tags:
      - datasets
      summary: List datasets
      operationId: list_datasets
      parameters:
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: Every loaded dataset
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, no-cache`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DatasetList'
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, no-cache`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
  /datasets/{id}:
    get:
      tags:
      - datasets
      summary: Describe a dataset
      operationId: get_dataset
      parameters:
      - name: id
        in: path
        description: Dataset id
        required: true
        schema:
          type: string
        example: paper
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: The dataset
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=31536000, immutable`; `public, no-cache` for the `fe` dataset, which a new release recomputes'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DatasetDetail'
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=31536000, immutable`; `public, no-cache` for the `fe` dataset, which a new release recomputes'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
        '404':
          description: Unknown dataset; `valid` lists the ids
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /datasets/{id}/coefficients:
    get:
      tags:
      - datasets
      summary: A dataset's fitted curves and surfaces
      operationId: get_coefficients
      parameters:
      - name: id
        in: path
        description: Dataset id
        required: true
        schema:
          type: string
        example: paper
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: Curves (Eq. 4) and surfaces (Eq. 12) with their statistics
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=31536000, immutable`; `public, no-cache` for the `fe` dataset, which a new release recomputes'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Coefficients'
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=31536000, immutable`; `public, no-cache` for the `fe` dataset, which a new release recomputes'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
        '404':
          description: Unknown dataset
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /datasets/{id}/sweep:
    get:
      tags:
      - datasets
      summary: A dataset's sweep table
      description: |-
        One row per angle, load case and muscle: force at the reference load, whole muscle length
        and moment arm. JSON by default; CSV with `Accept: text/csv` or `?format=csv`.
      operationId: get_sweep
      parameters:
      - name: id
        in: path
        description: Dataset id
        required: true
        schema:
          type: string
        example: paper
      - name: format
        in: query
        description: '`json` or `csv`; overrides the Accept header.'
        required: false
        schema:
          type: string
          enum:
          - json
          - csv
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: The sweep table
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=31536000, immutable`; `public, no-cache` for the `fe` dataset, which a new release recomputes'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
            Vary:
              schema:
                type: string
              description: '`accept`: the media type is chosen by the request''s Accept header'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Sweep'
            text/csv:
              schema:
                type: string
              example: |
                angle_deg,load_case,muscle,force_n,length_mm,moment_arm_mm,gravity_n,per_newton
                44,flexors,long_biceps,244,373,,17.15,1.627
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=31536000, immutable`; `public, no-cache` for the `fe` dataset, which a new release recomputes'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
            Vary:
              schema:
                type: string
              description: '`accept`: the media type is chosen by the request''s Accept header'
        '400':
          description: Unknown parameter or format
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown dataset
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '406':
          description: Without `format`, an Accept header that allows neither JSON nor CSV
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /effort:
    get:
      tags:
      - effort
      summary: Muscle effort at an angle and load
      description: |-
        The force each selected muscle must develop to hold the load at the wrist at this aperture
        angle (isometric): by default the FE rod forces from the dataset's fits, with the 95% band
        of the fit; with `sharing=rigid` or `static_optimization`, computed from the model's
        geometry at the angle itself (bands are then the answer itself: no fit is read). Every
        answer names its `sharing`.

        Three rules tie parameters together; the server enforces them, as no schema of a single
        parameter can: exactly one of `angle` and `flexion_deg` (else 400), exactly one of `load` and
        `mass_kg` (else 400), and without `extrapolate=true`, the aperture inside the dataset's
        `angle_range_deg` (`/datasets/{id}`; 44–164 for the built-in datasets, 16–136 as
        `flexion_deg`), else 422.
      operationId: get_effort
      parameters:
      - name: muscle
        in: query
        required: true
        schema:
          $ref: '#/components/schemas/MuscleName'
      - name: angle
        in: query
        description: |-
          Aperture angle in degrees (180 = fully extended, 44 = strongly flexed). Without
          `extrapolate=true` it must lie in the dataset's angle range (44–164 for the built-in
          datasets). Exactly one of `angle` and `flexion_deg` is required.
        required: false
        schema:
          type: number
          format: double
          example: 119.0
          maximum: 180
          minimum: 0
      - name: flexion_deg
        in: query
        description: |-
          The angle as OpenSim's flexion `r_elbow_flex` in degrees (0 = fully extended):
          180 − aperture.
        required: false
        schema:
          type: number
          format: double
          maximum: 180
          minimum: 0
      - name: load
        in: query
        description: |-
          External vertical load at the wrist in N (down for flexors, up for extensors). Exactly one
          of `load` and `mass_kg` is required.
        required: false
        schema:
          type: number
          format: double
          example: 235.0
          maximum: 10000
          minimum: 0
      - name: mass_kg
        in: query
        description: The load as a mass in kg held at the wrist (converted with g = 9.81 m/s²).
        required: false
        schema:
          type: number
          format: double
          maximum: 1000
          minimum: 0
      - name: dataset
        in: query
        description: 'Dataset id (see `/datasets`); default: the best one loaded (`fe`, else `paper`).'
        required: false
        schema:
          type: string
          example: paper
          minLength: 1
      - name: method
        in: query
        description: |-
          `curve` (Eq. 4 scaled by W/150, Eq. 8), `surface` (Eq. 12), or `fe`: the FE's own rod
          forces at this pose for the dataset's model (FE and job-made datasets; `paper` has none:
          422), no fit. With `fe`, gravity acts on the meshed bodies as in a solve, so
          `include_forearm` has no effect; the band is the FE's (zero width: a deterministic
          solve); the answer adds `fit_error_n` = the curve's answer minus the FE's, and a `note`.
          While the model's condensed segments are built (once, a few seconds), 503 with
          `Retry-After`.
        required: false
        schema:
          $ref: '#/components/schemas/Method'
          default: curve
      - name: include_forearm
        in: query
        description: |-
          Add the forearm's own weight as W_s' = m·g·a/b at the wrist (Eq. 10–11). With `false`,
          `load` already is the equivalent wrist load W. No effect with `method=fe` (the FE always
          has gravity on its bodies).
        required: false
        schema:
          type: boolean
          default: true
      - name: extrapolate
        in: query
        description: Evaluate the fit outside the dataset's angle range.
        required: false
        schema:
          type: boolean
          default: false
      - name: sharing
        in: query
        description: |-
          How the moment is shared among the group's muscles: `fe` (the FE rod forces of the
          dataset's sweep, the paper's method), `rigid` (the paper's rods on rigid bones: F_i =
          k_i·r_i·M / Σ k_j·r_j²) or `static_optimization` (OpenSim's criterion: minimise Σ
          (F_i/Fmax_i)² with 0 ≤ F_i ≤ Fmax_i, solved exactly). `rigid` and `static_optimization` are
          computed from the dataset's model geometry at the angle itself (422 on `paper`, which has
          none).
        required: false
        schema:
          $ref: '#/components/schemas/Sharing'
          default: fe
      - name: without
        in: query
        description: |-
          Muscles left out of the sharing: comma-separated ids or aliases (`without=brachioradialis`
          is OpenSim's arm26 muscle set). They are omitted from a group's answers; asking for one of
          them alone is a 422. Only with `sharing=rigid` or `static_optimization` (422 with `fe`).
        required: false
        schema:
          type: string
          example: brachioradialis
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: 'Effort of the muscle, or `{results: [...]}` for a group'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=60`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/EffortResponse'
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=60`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
        '400':
          description: A parameter is missing, repeated, unknown or malformed
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown muscle or dataset, or a muscle the dataset has no data for; `valid` lists the ids
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Angle outside the dataset's range (without extrapolate), or a negative, non-finite or absurd load
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'No dataset loaded yet, or (`method=fe`) the dataset''s FE model is being condensed: retry after `Retry-After` seconds'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /effort/batch:
    post:
      tags:
      - effort
      summary: Efforts of many points in one request
      description: |-
        Motion-capture frames, a recorded task: every point is `/effort`'s question (muscle, angle or
        flexion, load or mass), answered in order with exactly `/effort`'s answer, or with its own
        problem — one bad point never fails the batch. The dataset, method, `include_forearm` and
        `extrapolate` are shared by all points (query parameters, or fields of a JSON body). Up to
        100 000 points per request (413 beyond, and for a body over the route's size limit, by
        default 32 000 000 bytes).

        Bodies: `application/json` (`BatchBody`) or `text/csv` with a header row naming the columns
        — `muscle`, `angle` or `flexion_deg`, `load` or `mass_kg`, optionally `id` — and one point a
        row (an empty cell is a value left out). Answers: `application/json` (`BatchResponse`), or
        `text/csv` when the `Accept` header lists it before JSON.
      operationId: post_effort_batch
      parameters:
      - name: dataset
        in: query
        description: 'Dataset id (see `/datasets`); default: the best one loaded (`fe`, else `paper`).'
        required: false
        schema:
          type: string
          minLength: 1
        example: paper
      - name: method
        in: query
        description: '`curve` (Eq. 4 scaled by W/150, Eq. 8) or `surface` (Eq. 12); default `curve`.'
        required: false
        schema:
          type: string
          description: How an effort is evaluated.
          enum:
          - curve
          - surface
          - fe
      - name: include_forearm
        in: query
        description: Add the forearm's own weight at the wrist (Eq. 10–11); default true.
        required: false
        schema:
          type: boolean
      - name: extrapolate
        in: query
        description: Evaluate the fit outside the dataset's angle range; default false.
        required: false
        schema:
          type: boolean
      - name: sharing
        in: query
        description: How the moment is shared, as `/effort`'s `sharing`; default `fe`.
        required: false
        schema:
          type: string
          description: How a group's muscles share the moment.
          enum:
          - fe
          - rigid
          - static_optimization
      - name: without
        in: query
        description: Muscles left out of the sharing, as `/effort`'s `without`.
        required: false
        schema:
          type: string
        example: brachioradialis
      requestBody:
        description: The points, as JSON or as CSV.
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/BatchBody'
          text/csv:
            schema:
              type: string
            example: |
              muscle,angle,load,id
              long_biceps,119,235,frame-1
              flexors,94,150,frame-2
        required: true
      responses:
        '200':
          description: 'One answer per point, in order. As CSV: one row per point and muscle (a group''s point has a row per member), columns point (the point''s 0-based index), id, muscle, group, angle_deg, flexion_deg, load_n, wrist_equivalent_load_n, elbow_moment_nm (empty where the dataset has no geometry), effort_n, ci95_low_n, ci95_high_n, pi95_low_n, pi95_high_n, fmax_n, utilization, method, sharing, activation (empty outside `static_optimization`), extrapolated, slack, dataset, error; a point without an answer has one row with its muscle as given and the problem''s detail in `error`. Forces in N, angles in degrees (aperture), numbers in shortest round-trip form.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/BatchResponse'
            text/csv:
              schema:
                type: string
        '400':
          description: The body cannot be read (not JSON, an unknown top-level field, a CSV header without the columns it needs), or a query parameter is malformed or a setting is given differently in the query and in the body
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown dataset; `valid` lists the ids
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '406':
          description: The `Accept` header allows neither JSON nor CSV
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: More than 100 000 points, or a body over the route's size limit; the detail states the limit
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: The body is neither application/json nor text/csv
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: No dataset loaded yet
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /healthz:
    get:
      tags:
      - operations
      summary: Liveness
      operationId: healthz
      responses:
        '200':
          description: The process is up
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`no-store`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
  /jobs:
    get:
      tags:
      - jobs
      summary: List jobs
      operationId: list_jobs
      parameters:
      - name: state
        in: query
        description: Only jobs in this state.
        required: false
        schema:
          type: string
          description: Job states.
          enum:
          - queued
          - running
          - succeeded
          - failed
          - cancelled
      - name: kind
        in: query
        description: Only jobs of this kind.
        required: false
        schema:
          type: string
          description: Job kinds.
          enum:
          - solve
          - sweep
      - name: limit
        in: query
        description: Page size, 1–500 (default 50).
        required: false
        schema:
          type: integer
          format: int32
          maximum: 500
          minimum: 1
      - name: cursor
        in: query
        description: '`next_cursor` of the previous page.'
        required: false
        schema:
          type: string
          pattern: ^[1-9][0-9]{0,17}$
      responses:
        '200':
          description: A page of jobs, newest first
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`no-store`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobList'
        '400':
          description: Bad filter, limit or cursor
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - api_key: []
  /jobs/{id}:
    get:
      tags:
      - jobs
      summary: A job's state and progress
      operationId: get_job
      parameters:
      - name: id
        in: path
        description: Job id
        required: true
        schema:
          type: string
      responses:
        '200':
          description: The job
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`no-store`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '401':
          description: API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown job
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - api_key: []
    delete:
      tags:
      - jobs
      summary: Cancel a job
      description: |-
        A queued job never runs (200, cancelled); a running one stops at its next checkpoint (202,
        `cancel_requested`); a finished one cannot be cancelled (409).
      operationId: cancel_job
      parameters:
      - name: id
        in: path
        description: Job id
        required: true
        schema:
          type: string
      responses:
        '200':
          description: Cancelled
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`no-store`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '202':
          description: 'Running: it stops at its next checkpoint'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '401':
          description: API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown job
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Already finished
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - api_key: []
  /jobs/{id}/result:
    get:
      tags:
      - jobs
      summary: A finished job's result
      operationId: get_result
      parameters:
      - name: id
        in: path
        description: Job id
        required: true
        schema:
          type: string
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: 'A solve''s rows and balance, or a sweep''s `{"dataset": id}`'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`private, max-age=31536000, immutable`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
          content:
            application/json:
              schema:
                type: object
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`private, max-age=31536000, immutable`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
        '401':
          description: API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown job
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: The job has not succeeded (yet)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - api_key: []
  /jobs/{id}/result.vtu:
    get:
      tags:
      - jobs
      summary: A solve's field for ParaView
      description: |-
        A VTK XML file, as `application/xml`; the same bytes as `text/xml` (XML's text type) with
        `Accept: text/xml`, for clients (and generated ones) that read only text types.
      operationId: get_vtu
      parameters:
      - name: id
        in: path
        description: Job id
        required: true
        schema:
          type: string
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: 'VTK XML unstructured grid: displacement, von Mises, rod forces'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`private, max-age=31536000, immutable`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
            Vary:
              schema:
                type: string
              description: '`accept`: the media type is chosen by the request''s Accept header'
          content:
            application/xml:
              schema:
                type: string
            text/xml:
              schema:
                type: string
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`private, max-age=31536000, immutable`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
            Vary:
              schema:
                type: string
              description: '`accept`: the media type is chosen by the request''s Accept header'
        '401':
          description: API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown job, or a job without a field (sweeps)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '406':
          description: The Accept header allows neither application/xml nor text/xml
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: The job has not succeeded (yet)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - api_key: []
  /limits:
    get:
      tags:
      - effort
      summary: Safe angle ranges at a load
      description: |-
        The aperture intervals, within the dataset's angle range, where the muscle's effort stays at
        or under the limit (`within_deg`) and where it exceeds it (`exceeded_deg`): found by exact
        root bracketing on the fitted function, never by sampling, ends to 1e-9°. A group answers
        the intervals where every member stays within its own limit, plus `by_muscle`.
      operationId: get_limits
      parameters:
      - name: muscle
        in: query
        description: |-
          Muscle id, alias, or group (`flexors`, `extensors`, `all`: the angles where every
          member stays within its own limit).
        required: true
        schema:
          $ref: '#/components/schemas/MuscleName'
      - name: load
        in: query
        description: |-
          External vertical load at the wrist in N (down for flexors, up for extensors). Exactly
          one of `load` and `mass_kg` (enforced by the server).
        required: false
        schema:
          type: number
          format: double
          maximum: 10000
          minimum: 0
        example: 150.0
      - name: mass_kg
        in: query
        description: The load as a mass in kg held at the wrist (g = 9.81 m/s²).
        required: false
        schema:
          type: number
          format: double
          maximum: 1000
          minimum: 0
      - name: max_effort
        in: query
        description: |-
          The effort limit in N, the same for every member of a group. Exactly one of
          `max_effort` and `max_utilization` (enforced by the server).
        required: false
        schema:
          type: number
          format: double
          maximum: 100000
          exclusiveMinimum: 0
        example: 200.0
      - name: max_utilization
        in: query
        description: The limit as a fraction of each muscle's own Fmax, in (0, 1].
        required: false
        schema:
          type: number
          format: double
          maximum: 1
          exclusiveMinimum: 0
      - name: dataset
        in: query
        description: 'Dataset id (see `/datasets`); default: the best one loaded (`fe`, else `paper`).'
        required: false
        schema:
          type: string
          minLength: 1
        example: paper
      - name: method
        in: query
        description: |-
          `curve` (Eq. 4 scaled by W/150, Eq. 8) or `surface` (Eq. 12); default `curve`. `fe` is
          refused here (422): this route does not root-find on the FE yet.
        required: false
        schema:
          type: string
          description: How an effort is evaluated.
          enum:
          - curve
          - surface
          - fe
      - name: include_forearm
        in: query
        description: |-
          Add the forearm's own weight (Eq. 10–11); default true. With `false`, `load` already
          is the equivalent wrist load W.
        required: false
        schema:
          type: boolean
      - name: extrapolate
        in: query
        description: |-
          Search the whole physical range 0–180° (the fit evaluated outside its data) instead of
          the dataset's angle range; default false.
        required: false
        schema:
          type: boolean
      - name: sharing
        in: query
        description: |-
          How the moment is shared among the group's muscles: `fe` (the FE rod forces of the
          dataset's sweep, the paper's method), `rigid` (the paper's rods on rigid bones: F_i =
          k_i·r_i·M / Σ k_j·r_j²) or `static_optimization` (OpenSim's criterion: minimise Σ
          (F_i/Fmax_i)² with 0 ≤ F_i ≤ Fmax_i, solved exactly). `rigid` and `static_optimization` are
          computed from the dataset's model geometry at the angle itself (422 on `paper`, which has
          none).
        required: false
        schema:
          type: string
          description: How a group's muscles share the moment.
          enum:
          - fe
          - rigid
          - static_optimization
      - name: without
        in: query
        description: |-
          Muscles left out of the sharing: comma-separated ids or aliases (`without=brachioradialis`
          is OpenSim's arm26 muscle set). They are omitted from a group's answers; asking for one of
          them alone is a 422. Only with `sharing=rigid` or `static_optimization` (422 with `fe`).
        required: false
        schema:
          type: string
        example: brachioradialis
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: The intervals within and over the limit
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=60`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/LimitsAnswer'
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=60`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
        '400':
          description: A parameter is missing, repeated, unknown or malformed; not exactly one of `load`/`mass_kg` or of `max_effort`/`max_utilization`
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown muscle or dataset, or a muscle the dataset has no data for; `valid` lists the ids
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: A negative, non-finite or absurd load, or a limit out of its range
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'No dataset loaded yet, or (`method=fe`) the dataset''s FE model is being condensed: retry after `Retry-After` seconds'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /metrics:
    get:
      tags:
      - operations
      summary: Prometheus metrics
      description: |-
        Every name starts with `elbow_effort_`. Request counts and latency histograms per route and
        status, effort evaluations, the cache of condensed FE segments (`elbow_effort_fe_cache_entries`,
        `elbow_effort_fe_cache_bytes`, …), (with the job queue) queue depth, jobs by state, job
        durations and FE stage timings; the process's resident memory, CPU seconds, open and maximum
        file descriptors and threads (`elbow_effort_process_*`); and `elbow_effort_build_info{version,engine}`,
        always 1.
      operationId: metrics
      responses:
        '200':
          description: Prometheus text exposition format 0.0.4
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`no-store`'
          content:
            text/plain:
              schema:
                type: string
  /muscles:
    get:
      tags:
      - muscles
      summary: List muscles
      operationId: list_muscles
      parameters:
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: The seven elbow muscles
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, no-cache`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/MuscleList'
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, no-cache`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
  /openapi.yaml:
    get:
      tags:
      - operations
      summary: This API's OpenAPI 3.1 document
      description: |-
        YAML, as `application/yaml`; the same text as `text/plain` with `Accept: text/plain`, for
        clients (and generated ones) that read only text types.
      operationId: openapi_yaml
      parameters:
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: The OpenAPI document (YAML)
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, no-cache`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
            Vary:
              schema:
                type: string
              description: '`accept`: the media type is chosen by the request''s Accept header'
          content:
            application/yaml:
              schema:
                type: string
            text/plain:
              schema:
                type: string
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, no-cache`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
            Vary:
              schema:
                type: string
              description: '`accept`: the media type is chosen by the request''s Accept header'
        '406':
          description: The Accept header allows neither type
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /plots/curves.svg:
    get:
      tags:
      - plots
      summary: Effort curves of every muscle at one load
      description: |-
        Each selected muscle's required force against the aperture angle at this load: the fitted
        curve, its 95% band and the sweep's points; with `angle`, the `/effort` answer there marked;
        with `shade_max_effort`, the angles over that limit tinted (`/limits`' `exceeded_deg`). Bad
        parameters get the same problems as `/effort`.
      operationId: get_curves
      parameters:
      - name: muscle
        in: query
        description: 'The muscles drawn: a muscle, an alias or a group; default `all`.'
        required: false
        schema:
          $ref: '#/components/schemas/MuscleName'
      - name: angle
        in: query
        description: |-
          Marks the answer at this aperture angle (deg) on every curve; the same rules as
          `/effort`'s `angle`.
        required: false
        schema:
          type: number
          format: double
          example: 119.0
          maximum: 180
          minimum: 0
      - name: flexion_deg
        in: query
        description: |-
          The marked angle as OpenSim's flexion in degrees (0 = extended): 180 − aperture; at most
          one of `angle` and `flexion_deg`.
        required: false
        schema:
          type: number
          format: double
          maximum: 180
          minimum: 0
      - name: load
        in: query
        description: External vertical wrist load in N; exactly one of `load` and `mass_kg`.
        required: false
        schema:
          type: number
          format: double
          example: 150.0
          maximum: 10000
          minimum: 0
      - name: mass_kg
        in: query
        description: The load as a mass in kg held at the wrist (g = 9.81 m/s²).
        required: false
        schema:
          type: number
          format: double
          maximum: 1000
          minimum: 0
      - name: dataset
        in: query
        description: 'Dataset id (see `/datasets`); default: the best one loaded.'
        required: false
        schema:
          type: string
          example: paper
          minLength: 1
      - name: method
        in: query
        description: '`curve` (Eq. 4, Eq. 8) or `surface` (Eq. 12 at this load).'
        required: false
        schema:
          $ref: '#/components/schemas/Method'
          default: curve
      - name: include_forearm
        in: query
        description: 'Add the forearm''s own weight (Eq. 10–11); `false`: `load` already is W.'
        required: false
        schema:
          type: boolean
          default: true
      - name: extrapolate
        in: query
        description: Allow a marked `angle` outside the dataset's range (the curves are widened to it).
        required: false
        schema:
          type: boolean
          default: false
      - name: sharing
        in: query
        description: |-
          How the moment is shared, as `/effort`'s `sharing`: each curve is `/effort`'s answer at
          every angle (the sweep's points stay the FE's, so `rigid` shows how far it is from them).
        required: false
        schema:
          $ref: '#/components/schemas/Sharing'
          default: fe
      - name: without
        in: query
        description: Muscles left out of the sharing, as `/effort`'s `without`.
        required: false
        schema:
          type: string
          example: brachioradialis
      - name: shade_max_effort
        in: query
        description: |-
          An effort limit in N: the angles where a drawn muscle's effort exceeds it are tinted,
          the intervals `/limits` answers (`exceeded_deg`) for the same muscle, load and method
          with `max_effort` = this limit.
        required: false
        schema:
          type: number
          format: double
          example: 200.0
          maximum: 100000
          exclusiveMinimum: 0
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: 'The plot (SVG); the same text as `text/xml` with `Accept: text/xml`'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=60`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
            Vary:
              schema:
                type: string
              description: '`accept`: the media type is chosen by the request''s Accept header'
          content:
            image/svg+xml:
              schema:
                type: string
            text/xml:
              schema:
                type: string
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=60`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
            Vary:
              schema:
                type: string
              description: '`accept`: the media type is chosen by the request''s Accept header'
        '400':
          description: A parameter is missing, repeated, unknown or malformed
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown muscle or dataset, or a muscle the dataset has no data for
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '406':
          description: The Accept header allows neither image/svg+xml nor text/xml
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Angle outside the dataset's range (without extrapolate), or a load out of range
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: 'No dataset loaded yet, or (`method=fe`) the dataset''s FE model is being condensed: retry after `Retry-After` seconds'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /plots/surface.svg:
    get:
      tags:
      - plots
      summary: A muscle's Eq. 12 surface over angle × load
      description: |-
        The heat map of the force one muscle needs over aperture angle × equivalent wrist load W
        (forearm included), with the contour where it reaches the muscle's Fmax.
      operationId: get_surface
      parameters:
      - name: muscle
        in: query
        required: true
        schema:
          $ref: '#/components/schemas/SingleMuscleName'
      - name: dataset
        in: query
        description: 'Dataset id (see `/datasets`); default: the best one loaded.'
        required: false
        schema:
          type: string
          example: paper
          minLength: 1
      - name: If-None-Match
        in: header
        description: 'ETags of copies the client holds (a comma-separated list, or `*`): if one matches the answer''s (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a body'
        required: false
        schema:
          type: string
      responses:
        '200':
          description: 'The plot (SVG); the same text as `text/xml` with `Accept: text/xml`'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=60`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
            Vary:
              schema:
                type: string
              description: '`accept`: the media type is chosen by the request''s Accept header'
          content:
            image/svg+xml:
              schema:
                type: string
            text/xml:
              schema:
                type: string
        '304':
          description: 'Not modified: the copy whose ETag the request sent in If-None-Match is current. No body; the headers a cache refreshes its copy with.'
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`public, max-age=60`'
            ETag:
              schema:
                type: string
              description: 'A strong entity tag of the bytes sent (a compressed answer has its own): send it back in If-None-Match to revalidate'
            Vary:
              schema:
                type: string
              description: '`accept`: the media type is chosen by the request''s Accept header'
        '400':
          description: A parameter is missing, repeated, unknown or malformed, or a group named
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: Unknown muscle or dataset, or a muscle the dataset has no data for
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '406':
          description: The Accept header allows neither image/svg+xml nor text/xml
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: No dataset loaded yet
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /readyz:
    get:
      tags:
      - operations
      summary: Readiness
      operationId: readyz
      responses:
        '200':
          description: Datasets are loaded; effort queries will be answered
          headers:
            Cache-Control:
              schema:
                type: string
              description: '`no-store`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
        '503':
          description: Still loading or computing the start-up datasets, or shutting down (from the first stop signal)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /solve:
    post:
      tags:
      - jobs
      summary: Run one FE configuration in the background
      description: |-
        Angle(s), load, direction and model overrides; answers 202 with `Location: /jobs/{id}`.
        The result carries the sweep's rows and balance for the configuration(s), with peak von Mises
        stresses per body and tissue (overall and away from the spider patches), joint reaction,
        wrist displacement and rotation; `result.vtu` the first one's field.

        With `"fields": false` (forces, balance and statics only) on a hinge model whose condensed
        segments are cached (the default model's are, once warm: `/readyz` `fe_warm`), the answer is
        200 at once with `{"result": …}` and no job; otherwise it is queued as usual (and the
        model's segments start building, so the next such request is immediate).
      operationId: post_solve
      parameters:
      - name: wait
        in: query
        description: |-
          Seconds to wait for the job to finish before answering (0–60); then 200 with the result,
          or 202 if it is still going.
        required: false
        schema:
          type: number
          format: double
          maximum: 60
          minimum: 0
      - name: Idempotency-Key
        in: header
        description: Any 1–255 visible ASCII characters chosen by the client.
        required: false
        schema:
          type:
          - string
          - 'null'
          pattern: ^[\x21-\x7E]{1,255}$
      requestBody:
        description: What to solve
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/SolveBody'
        required: true
      responses:
        '200':
          description: 'Finished within `wait`: the job with its result; or, `fields: false` on a cached model, the result at once without a job (`ImmediateSolve`, no `Location`)'
          headers:
            Location:
              schema:
                type: string
              description: /jobs/{id}
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SolveAnswer'
          links:
            field:
              operationId: get_vtu
              parameters:
                id: $response.body#/id
              description: The first configuration's field, once it has succeeded
            job:
              operationId: get_job
              parameters:
                id: $response.body#/id
              description: The job's state
            result:
              operationId: get_result
              parameters:
                id: $response.body#/id
              description: Its result, once it has succeeded
        '202':
          description: Queued or running; follow `Location`
          headers:
            Location:
              schema:
                type: string
              description: /jobs/{id}
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
          links:
            field:
              operationId: get_vtu
              parameters:
                id: $response.body#/id
              description: The first configuration's field, once it has succeeded
            job:
              operationId: get_job
              parameters:
                id: $response.body#/id
              description: The job's state
            result:
              operationId: get_result
              parameters:
                id: $response.body#/id
              description: Its result, once it has succeeded
        '400':
          description: Malformed body or parameter
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Body is not JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Out of range (angle, load, h, overrides; h too small for memory) or an idempotency key reused with another body
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: Job queue full (see Retry-After)
          headers:
            Retry-After:
              schema:
                type: integer
                format: int64
                minimum: 0
              description: Seconds
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - api_key: []
  /sweeps:
    post:
      tags:
      - jobs
      summary: Run a full sweep in the background; on success it becomes a dataset
      description: |-
        Same body as `/solve`; `angles` defaults to the paper's 13. The result is
        `{"dataset": "<id>"}`, which `/effort?dataset=<id>` and `/datasets/<id>/…` then serve.
      operationId: post_sweeps
      parameters:
      - name: wait
        in: query
        description: |-
          Seconds to wait for the job to finish before answering (0–60); then 200 with the result,
          or 202 if it is still going.
        required: false
        schema:
          type: number
          format: double
          maximum: 60
          minimum: 0
      - name: Idempotency-Key
        in: header
        description: Any 1–255 visible ASCII characters chosen by the client.
        required: false
        schema:
          type:
          - string
          - 'null'
          pattern: ^[\x21-\x7E]{1,255}$
      requestBody:
        description: What to sweep; optional (no body, like `{}`, is the paper's default sweep)
        content:
          application/json:
            schema:
              oneOf:
              - $ref: '#/components/schemas/SweepBody'
              - type: 'null'
      responses:
        '200':
          description: 'Finished within `wait`: the job with its result'
          headers:
            Location:
              schema:
                type: string
              description: /jobs/{id}
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobWithResult'
          links:
            job:
              operationId: get_job
              parameters:
                id: $response.body#/id
              description: The job's state
            result:
              operationId: get_result
              parameters:
                id: $response.body#/id
              description: 'Its result (`{"dataset": id}`), once it has succeeded'
        '202':
          description: Queued or running; follow `Location`
          headers:
            Location:
              schema:
                type: string
              description: /jobs/{id}
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
          links:
            job:
              operationId: get_job
              parameters:
                id: $response.body#/id
              description: The job's state
            result:
              operationId: get_result
              parameters:
                id: $response.body#/id
              description: 'Its result (`{"dataset": id}`), once it has succeeded'
        '400':
          description: Malformed body or parameter
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Body is not JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Out of range, or an idempotency key reused with another body
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: Job queue full (see Retry-After)
          headers:
            Retry-After:
              schema:
                type: integer
                format: int64
                minimum: 0
              description: Seconds
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - api_key: []
components:
  schemas:
    BalanceRow:
      type: object
      description: |-
        One solve's statics: the external moment about the elbow axis (flexing positive: what the
        muscles and the joint must supply against the load and the forearm's weight) and who
        carries it; FE solves add the joint reaction, wrist displacement and rotation, and peak
        stresses.
      required:
      - angle_deg
      - load_case
      - external_moment_nmm
      - muscle_moment_nmm
      - joint_moment_nmm
      properties:
        angle_deg:
          type: number
          format: double
        external_moment_nmm:
          type: number
          format: double
        joint_moment_nmm:
          type: number
          format: double
        joint_reaction_n:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: Force the humerus applies to the forearm through the joint, N (world frame).
        load_case:
          $ref: '#/components/schemas/MuscleGroup'
        max_von_mises_mpa:
          type:
          - object
          - 'null'
          description: |-
            Largest nodal von Mises stress per body, MPa: the larger of its bone's and its
            cartilage's, each averaged over its own elements (`stresses` has both).
          additionalProperties:
            type: number
            format: double
          propertyNames:
            type: string
        muscle_moment_nmm:
          type: number
          format: double
          description: Σ F_i·r_i.
        stresses:
          type:
          - array
          - 'null'
          items:
            $ref: '#/components/schemas/TissueStress'
          description: Peak von Mises stresses per body and tissue, overall and away from the spider patches.
        wrist_displacement_mm:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: Displacement of the wrist point, mm (world frame).
        wrist_rotation_deg:
          type:
          - number
          - 'null'
          format: double
          description: |-
            The wrist's rotation about the elbow axis beyond the rigid pose, degrees, positive when
            the deformation opens the elbow (docs/MODEL.md, "Wrist rotation").
    BatchBody:
      type: object
      description: A batch as a JSON body.
      required:
      - points
      properties:
        dataset:
          type: string
          description: |-
            Dataset id (see `/datasets`); default: the best one loaded. The `dataset` query
            parameter, when also given, must be the same (so for every setting here).
          example: paper
          minLength: 1
        extrapolate:
          type: boolean
          description: Evaluate the fit outside the dataset's angle range.
          default: false
        include_forearm:
          type: boolean
          description: Add the forearm's own weight as W_s' = m·g·a/b at the wrist (Eq. 10–11).
          default: true
        method:
          $ref: '#/components/schemas/Method'
          description: '`curve` (Eq. 4 scaled by W/150, Eq. 8) or `surface` (Eq. 12).'
          default: curve
        points:
          type: array
          items:
            $ref: '#/components/schemas/BatchPoint'
          description: The points, answered in this order; at most 100 000 (413 beyond).
          maxItems: 100000
        sharing:
          $ref: '#/components/schemas/Sharing'
          description: How the moment is shared among the group's muscles, as `/effort`'s `sharing`.
          default: fe
        without:
          type: string
          description: Muscles left out of the sharing, comma-separated, as `/effort`'s `without`.
          example: brachioradialis
      additionalProperties: false
    BatchEffort:
      type: object
      description: One muscle's effort (as `/effort` answers it), with the point's id.
      required:
      - dataset
      - muscle
      - group
      - angle_deg
      - flexion_deg
      - load_n
      - wrist_equivalent_load_n
      - effort_n
      - ci95_n
      - fmax_n
      - utilization
      - method
      - sharing
      - without
      - extrapolated
      - slack
      - units
      properties:
        activation:
          type:
          - number
          - 'null'
          format: double
          description: |-
            F / Fmax under `static_optimization` (its criterion's variable, in 0…1); `null` for the
            other criteria (see `utilization`).
        angle_deg:
          type: number
          format: double
        ci95_n:
          type: array
          items:
            type: number
            format: double
          description: 95% confidence band of the fitted effort (the fit's covariance), [lower, upper].
          maxItems: 2
          minItems: 2
        dataset:
          type: string
        effort_n:
          type: number
          format: double
        elbow_moment_nm:
          type:
          - number
          - 'null'
          format: double
          description: |-
            The external moment about the elbow axis that the muscles balance, N·m, flexing positive
            (docs/CONVENTIONS.md, Moments): from the dataset's model geometry at this angle; `null`
            where the dataset has none (`paper`).
        extrapolated:
          type: boolean
          description: |-
            True when the answer lies outside the data the fit was made on: an angle outside the
            dataset's range (`extrapolate=true`), or for a surface an equivalent load W outside its
            fitted range.
        fit_error_n:
          type:
          - number
          - 'null'
          format: double
          description: |-
            `method=fe` only: the curve's answer (Eq. 4 through the load model, the forearm's weight
            included) minus the FE's, N — what the fit costs at this pose.
        flexion_deg:
          type: number
          format: double
          description: OpenSim's flexion angle, 180 − `angle_deg` (0 = fully extended), degrees.
          maximum: 180
          minimum: 0
        fmax_n:
          type: number
          format: double
        group:
          $ref: '#/components/schemas/MuscleGroup'
        id:
          type: string
          description: The point's `id`, when it had one (a number is echoed as text).
        load_n:
          type: number
          format: double
        method:
          $ref: '#/components/schemas/Method'
          description: |-
            How the curve is read for the `fe` sharing; the other criteria are computed from the
            geometry at the angle itself, and `method` has no effect on them.
        muscle:
          $ref: '#/components/schemas/Muscle'
        note:
          type:
          - string
          - 'null'
          description: |-
            `method=fe` only: what the FE answer is and is not (gravity on the meshed bodies,
            `include_forearm` without effect, the band of a deterministic solve).
        pi95_n:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: '95% prediction band (curve method): where a new FE solve at this angle would fall.'
          maxItems: 2
          minItems: 2
        sharing:
          $ref: '#/components/schemas/Sharing'
          description: How the moment was shared among the group's muscles.
        slack:
          type: boolean
          description: |-
            True when the muscle need not pull at all (e.g. an upward load smaller than the forearm's
            weight leaves the extensors slack): effort is then 0.
        units:
          $ref: '#/components/schemas/Units'
        utilization:
          type: number
          format: double
        without:
          type: array
          items:
            $ref: '#/components/schemas/Muscle'
          description: The muscles `without=` left out of the sharing (they carry nothing).
        wrist_equivalent_load_n:
          type: number
          format: double
    BatchGroupEfforts:
      type: object
      description: A group's answer in a batch.
      required:
      - results
      properties:
        id:
          type: string
          description: The point's `id`, when it had one (a number is echoed as text).
        results:
          type: array
          items:
            $ref: '#/components/schemas/Effort'
          description: One effort per member of the group that the dataset has.
    BatchPoint:
      type: object
      description: |-
        One question of a batch: `/effort`'s muscle, angle and load. Exactly one of `angle` and
        `flexion_deg`, exactly one of `load` and `mass_kg`, and without `extrapolate` an angle in the
        dataset's range (44–164° for the built-in datasets): the server checks these per point, and
        a point that breaks one gets `{"error": <problem>}` in its place while the others are
        answered. So does a point with a field of the wrong type or an unknown field.
      required:
      - muscle
      properties:
        angle:
          type: number
          format: double
          description: Aperture angle in degrees (180 = fully extended, 44 = strongly flexed).
          example: 119.0
          maximum: 180
          minimum: 0
        flexion_deg:
          type: number
          format: double
          description: |-
            Flexion in degrees (0 = fully extended; OpenSim's `r_elbow_flex`): aperture = 180 −
            flexion_deg.
          maximum: 180
          minimum: 0
        id:
          type: string
          description: |-
            The client's name for the point (a frame number or a string), echoed as text in its
            answer.
          example: frame-0001
        load:
          type: number
          format: double
          description: External vertical load at the wrist in N (down for flexors, up for extensors).
          example: 235.0
          maximum: 10000
          minimum: 0
        mass_kg:
          type: number
          format: double
          description: The load as a mass in kg held at the wrist (converted with g = 9.81 m/s²).
          maximum: 1000
          minimum: 0
        muscle:
          $ref: '#/components/schemas/MuscleName'
    BatchPointError:
      type: object
      description: A point that could not be answered; the others were.
      required:
      - error
      properties:
        error:
          $ref: '#/components/schemas/Problem'
          description: |-
            The problem `/effort` would answer for this point's question (its `status` is what
            `/effort` would have answered; the batch itself is 200).
        id:
          type: string
          description: The point's `id`, when it had one (a number is echoed as text).
    BatchResponse:
      type: object
      description: 'A batch''s JSON answer: one entry per point, in the points'' order.'
      required:
      - results
      properties:
        results:
          type: array
          items:
            $ref: '#/components/schemas/BatchResult'
    BatchResult:
      oneOf:
      - $ref: '#/components/schemas/BatchEffort'
      - $ref: '#/components/schemas/BatchGroupEfforts'
      - $ref: '#/components/schemas/BatchPointError'
      description: 'One point''s answer: one muscle''s effort, a group''s efforts, or the point''s problem.'
    CapacityAnswer:
      type: object
      description: The largest wrist load within the limit.
      required:
      - dataset
      - muscle
      - angle_deg
      - flexion_deg
      - max_load_n
      - max_mass_kg
      - limiting_muscle
      - feasible
      - method
      - effort_method
      - sharing
      - without
      - include_forearm
      properties:
        angle_deg:
          type: number
          format: double
          description: The aperture, degrees (180 = fully extended).
          maximum: 180
          minimum: 0
        by_muscle:
          type:
          - array
          - 'null'
          items:
            $ref: '#/components/schemas/CapacityAnswer'
          description: 'For a group: one answer per member the dataset has.'
        dataset:
          type: string
        effort_method:
          $ref: '#/components/schemas/Method'
          description: 'How the effort is evaluated: `curve`, `surface` or `fe`, as on `/effort`.'
        feasible:
          type: boolean
          description: False when even no load at the wrist exceeds the limit.
        flexion_deg:
          type: number
          format: double
          description: OpenSim's flexion angle, 180 − `angle_deg`, degrees.
          maximum: 180
          minimum: 0
        include_forearm:
          type: boolean
          description: Whether the forearm's own weight was added to the load, as on `/effort`.
        limit_n:
          type:
          - number
          - 'null'
          format: double
          description: The limit, N; `null` for a group held to a fraction of each member's own Fmax.
          maximum: 100000
          exclusiveMinimum: 0
        limiting_muscle:
          $ref: '#/components/schemas/Muscle'
          description: The member that sets `max_load_n` (the muscle itself for one muscle).
        max_load_n:
          type: number
          format: double
          description: |-
            The largest external wrist load, N, within the limit: 0 when infeasible, and at most
            10000 (the largest load the service accepts).
          maximum: 10000
          minimum: 0
        max_mass_kg:
          type: number
          format: double
          description: '`max_load_n` as a mass held at the wrist, kg (g = 9.81 m/s²).'
          maximum: 1019.37
          minimum: 0
        method:
          $ref: '#/components/schemas/CapacityMethod'
          description: How `max_load_n` was found.
        muscle:
          type: string
          description: The muscle id, or the group's name.
        reason:
          type:
          - string
          - 'null'
          description: |-
            Why the answer is 0 (infeasible) or capped at the largest load accepted; `null`
            otherwise.
        sharing:
          $ref: '#/components/schemas/Sharing'
          description: How the moment is shared among the group's muscles, as on `/effort`.
        without:
          type: array
          items:
            $ref: '#/components/schemas/Muscle'
          description: The muscles `without=` left out of the sharing.
    CapacityMethod:
      type: string
      description: How a capacity was found.
      enum:
      - exact_affine_in_load
      - exact_inverse_of_sharing
      - exact_piecewise_affine_fe
    Coefficients:
      type: object
      description: 'Every muscle''s fits: its Eq. 4 curve and Eq. 12 surface, coefficients of α in degrees.'
      required:
      - dataset
      - reference_load_n
      - muscles
      properties:
        dataset:
          type: string
        muscles:
          type: object
          additionalProperties:
            $ref: '#/components/schemas/MuscleCoefficients'
          propertyNames:
            type: string
            description: One elbow muscle (a musculotendon unit modelled as one ROD element).
            enum:
            - long_biceps
            - short_biceps
            - brachialis
            - brachioradialis
            - long_triceps
            - lateral_triceps
            - medial_triceps
        reference_load_n:
          type: number
          format: double
          description: The equivalent wrist load W (N) the curves are at.
    CurveCoefficients:
      type: object
      description: Eq. 4 curve of one muscle with MATLAB-style statistics.
      required:
      - degree
      - coefficients
      - ci95
      - sse
      - r2
      - adj_r2
      - rmse
      - n
      properties:
        adj_r2:
          type: number
          format: double
        ci95:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
          description: 95% bounds of every coefficient (Student t, n − p degrees of freedom).
        coefficients:
          type: array
          items:
            type: number
            format: double
          description: a0, a1, … of Σ a_i α^i, α in degrees, full f64 precision.
        degree:
          type: integer
          minimum: 0
        n:
          type: integer
          minimum: 0
        r2:
          type: number
          format: double
        rmse:
          type: number
          format: double
        sse:
          type: number
          format: double
    DatasetDetail:
      allOf:
      - $ref: '#/components/schemas/DatasetInfo'
      - type: object
        required:
        - curve_degrees
        - rows
        properties:
          curve_degrees:
            type: object
            description: Degree of each muscle's Eq. 4 curve.
            additionalProperties:
              type: integer
              minimum: 0
            propertyNames:
              type: string
              description: One elbow muscle (a musculotendon unit modelled as one ROD element).
              enum:
              - long_biceps
              - short_biceps
              - brachialis
              - brachioradialis
              - long_triceps
              - lateral_triceps
              - medial_triceps
          rows:
            type: integer
            description: Number of rows in the sweep table.
            minimum: 0
      description: One dataset's summary plus how its curves were fitted.
    DatasetInfo:
      type: object
      description: Summary of a dataset, as `/datasets` lists it.
      required:
      - id
      - title
      - kind
      - source
      - angles_deg
      - angle_range_deg
      - muscles
      - load_model
      - surface_load_range_n
      properties:
        angle_range_deg:
          type: array
          items:
            type: number
            format: double
          description: '[lowest, highest] angle of the sweep: `/effort` answers inside it without `extrapolate`.'
          maxItems: 2
          minItems: 2
        angles_deg:
          type: array
          items:
            type: number
            format: double
        id:
          type: string
        kind:
          $ref: '#/components/schemas/DatasetKind'
        load_model:
          $ref: '#/components/schemas/LoadModel'
        model_hash:
          type:
          - string
          - 'null'
        muscles:
          type: array
          items:
            $ref: '#/components/schemas/Muscle'
        source:
          type: string
        surface_load_range_n:
          type: array
          items:
            type: number
            format: double
          description: Range of W over which the surfaces were fitted.
          maxItems: 2
          minItems: 2
        title:
          type: string
    DatasetKind:
      type: string
      description: Where a dataset's numbers came from.
      enum:
      - paper
      - fe
      - job
    DatasetList:
      type: object
      description: All datasets and the default one.
      required:
      - datasets
      properties:
        datasets:
          type: array
          items:
            $ref: '#/components/schemas/DatasetInfo'
        default:
          type:
          - string
          - 'null'
          description: The dataset `/effort` uses when none is named.
    Direction:
      type: string
      description: 'Load direction(s) of a solve: the paper''s two models.'
      enum:
      - down
      - up
      - both
    Effort:
      type: object
      description: The answer for one muscle.
      required:
      - dataset
      - muscle
      - group
      - angle_deg
      - flexion_deg
      - load_n
      - wrist_equivalent_load_n
      - effort_n
      - ci95_n
      - fmax_n
      - utilization
      - method
      - sharing
      - without
      - extrapolated
      - slack
      - units
      properties:
        activation:
          type:
          - number
          - 'null'
          format: double
          description: |-
            F / Fmax under `static_optimization` (its criterion's variable, in 0…1); `null` for the
            other criteria (see `utilization`).
        angle_deg:
          type: number
          format: double
        ci95_n:
          type: array
          items:
            type: number
            format: double
          description: 95% confidence band of the fitted effort (the fit's covariance), [lower, upper].
          maxItems: 2
          minItems: 2
        dataset:
          type: string
        effort_n:
          type: number
          format: double
        elbow_moment_nm:
          type:
          - number
          - 'null'
          format: double
          description: |-
            The external moment about the elbow axis that the muscles balance, N·m, flexing positive
            (docs/CONVENTIONS.md, Moments): from the dataset's model geometry at this angle; `null`
            where the dataset has none (`paper`).
        extrapolated:
          type: boolean
          description: |-
            True when the answer lies outside the data the fit was made on: an angle outside the
            dataset's range (`extrapolate=true`), or for a surface an equivalent load W outside its
            fitted range.
        fit_error_n:
          type:
          - number
          - 'null'
          format: double
          description: |-
            `method=fe` only: the curve's answer (Eq. 4 through the load model, the forearm's weight
            included) minus the FE's, N — what the fit costs at this pose.
        flexion_deg:
          type: number
          format: double
          description: OpenSim's flexion angle, 180 − `angle_deg` (0 = fully extended), degrees.
          maximum: 180
          minimum: 0
        fmax_n:
          type: number
          format: double
        group:
          $ref: '#/components/schemas/MuscleGroup'
        load_n:
          type: number
          format: double
        method:
          $ref: '#/components/schemas/Method'
          description: |-
            How the curve is read for the `fe` sharing; the other criteria are computed from the
            geometry at the angle itself, and `method` has no effect on them.
        muscle:
          $ref: '#/components/schemas/Muscle'
        note:
          type:
          - string
          - 'null'
          description: |-
            `method=fe` only: what the FE answer is and is not (gravity on the meshed bodies,
            `include_forearm` without effect, the band of a deterministic solve).
        pi95_n:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: '95% prediction band (curve method): where a new FE solve at this angle would fall.'
          maxItems: 2
          minItems: 2
        sharing:
          $ref: '#/components/schemas/Sharing'
          description: How the moment was shared among the group's muscles.
        slack:
          type: boolean
          description: |-
            True when the muscle need not pull at all (e.g. an upward load smaller than the forearm's
            weight leaves the extensors slack): effort is then 0.
        units:
          $ref: '#/components/schemas/Units'
        utilization:
          type: number
          format: double
        without:
          type: array
          items:
            $ref: '#/components/schemas/Muscle'
          description: The muscles `without=` left out of the sharing (they carry nothing).
        wrist_equivalent_load_n:
          type: number
          format: double
    EffortGroup:
      type: object
      description: The efforts of every muscle of a group that the dataset has.
      required:
      - results
      properties:
        results:
          type: array
          items:
            $ref: '#/components/schemas/Effort'
    EffortResponse:
      oneOf:
      - $ref: '#/components/schemas/Effort'
      - $ref: '#/components/schemas/EffortGroup'
      description: One muscle's effort, or a group's.
    GeometryChoice:
      type: string
      description: Geometry of the solves.
      enum:
      - linear
      - nonlinear
    Health:
      type: object
      required:
      - status
      properties:
        datasets:
          type:
          - array
          - 'null'
          items:
            type: string
          description: Loaded datasets (readiness only).
        fe_warm:
          type:
          - boolean
          - 'null'
          description: |-
            Readiness only: whether the default model's condensed FE segments are in memory, so
            that `method=fe` on `fe` answers at once (`false`: still building in the background;
            such requests answer 503 with `Retry-After` meanwhile). Readiness does not wait for it.
        job_store:
          type:
          - string
          - 'null'
          description: |-
            Readiness only, on a replica with a job store: `ok` when the store answered just now,
            `unavailable` when it did not (PostgreSQL down or unreachable: the job routes answer 503
            with `Retry-After` meanwhile, and nothing is lost). Effort queries do not need the
            store, so the replica stays ready either way; `job_store_detail` says why.
        job_store_detail:
          type:
          - string
          - 'null'
          description: Why the job store is unavailable (readiness only).
        status:
          type: string
          description: '`ok` when the process serves requests; `ready` when it can answer effort queries.'
    ImmediateSolve:
      type: object
      description: |-
        A solve answered at once, without a job: `"fields": false` on a model whose condensed
        segments are cached (forces, balance and statics; no stresses, no `.vtu`).
      required:
      - result
      properties:
        result:
          $ref: '#/components/schemas/SolveResult'
          description: What a solve job's result holds (`GET /jobs/{id}/result`), `vtu` null.
      additionalProperties: false
    Job:
      type: object
      description: A job as the API shows it.
      required:
      - id
      - kind
      - state
      - progress
      - created_at
      - cancel_requested
      - attempts
      properties:
        attempts:
          type: integer
          format: int32
          description: Runs started and not handed back cleanly (a crash restarts the job).
          minimum: 0
        cancel_requested:
          type: boolean
          description: A cancel was asked for while it ran; it stops at its next checkpoint.
        created_at:
          type: string
          description: RFC 3339 UTC timestamps.
        error:
          type:
          - string
          - 'null'
          description: Why the job failed.
        finished_at:
          type:
          - string
          - 'null'
        id:
          type: string
        kind:
          type: string
          description: Job kinds.
          enum:
          - solve
          - sweep
        progress:
          type: number
          format: double
          description: Fraction done, 0–1.
          maximum: 1
          minimum: 0
        stage:
          type:
          - string
          - 'null'
          description: 'Current stage: meshing, assembling, factorizing, solving, recovering, fitting, storing.'
        started_at:
          type:
          - string
          - 'null'
        state:
          type: string
          description: Job states.
          enum:
          - queued
          - running
          - succeeded
          - failed
          - cancelled
    JobList:
      type: object
      description: One page of jobs, newest first.
      required:
      - jobs
      properties:
        jobs:
          type: array
          items:
            $ref: '#/components/schemas/Job'
        next_cursor:
          type:
          - string
          - 'null'
          description: Pass as `cursor` for the next page; absent on the last.
    JobWithResult:
      allOf:
      - $ref: '#/components/schemas/Job'
      - type: object
        properties:
          result:
            type:
            - object
            - 'null'
            description: |-
              The result (`GET /jobs/{id}/result`) when the job succeeded; null when it failed or was
              cancelled (its `error` says why).
      description: A finished job with its result (`?wait=` that saw it finish).
    JointChoice:
      type: string
      description: Joint model of an override.
      enum:
      - hinge
      - cartilage_ties
    LimitsAnswer:
      type: object
      description: Where the effort stays within the limit, and where it does not.
      required:
      - dataset
      - muscle
      - load_n
      - within_deg
      - exceeded_deg
      - angle_range_deg
      - method
      - effort_method
      - sharing
      - without
      - include_forearm
      properties:
        angle_range_deg:
          type: array
          items:
            type: number
            format: double
            maximum: 180
            minimum: 0
          description: 'The range searched, degrees: the dataset''s angle range, or 0–180° with `extrapolate=true`.'
          maxItems: 2
          minItems: 2
        by_muscle:
          type:
          - array
          - 'null'
          items:
            $ref: '#/components/schemas/LimitsAnswer'
          description: 'For a group: one answer per member the dataset has.'
        dataset:
          type: string
        effort_method:
          $ref: '#/components/schemas/Method'
          description: 'How the effort is evaluated: `curve`, `surface` or `fe`, as on `/effort`.'
        exceeded_deg:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
              maximum: 180
              minimum: 0
            maxItems: 2
            minItems: 2
          description: 'Aperture intervals [lo, hi], degrees, ascending: the rest of `angle_range_deg`, where the effort exceeds the limit (some member''s, for a group).'
        include_forearm:
          type: boolean
          description: Whether the forearm's own weight was added to the load, as on `/effort`.
        limit_n:
          type:
          - number
          - 'null'
          format: double
          description: |-
            The limit, N; `null` for a group held to a fraction of each member's own Fmax (each
            member's is in `by_muscle`).
          maximum: 100000
          exclusiveMinimum: 0
        load_n:
          type: number
          format: double
          description: The external wrist load, N.
          maximum: 10000
          minimum: 0
        method:
          $ref: '#/components/schemas/LimitsMethod'
          description: How the interval ends were found.
        muscle:
          type: string
          description: The muscle id, or the group's name.
        sharing:
          $ref: '#/components/schemas/Sharing'
          description: How the moment is shared among the group's muscles, as on `/effort`.
        within_deg:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
              maximum: 180
              minimum: 0
            maxItems: 2
            minItems: 2
          description: Aperture intervals [lo, hi], degrees, ascending, where the effort is at or under the limit (every member's, for a group). Interior ends are exact to 1e-9°.
        without:
          type: array
          items:
            $ref: '#/components/schemas/Muscle'
          description: The muscles `without=` left out of the sharing.
    LimitsMethod:
      type: string
      description: How the interval ends were found.
      enum:
      - exact_root_bracketing
      - sampled_root_bracketing
    LoadModel:
      type: object
      description: Parameters of Eq. 7–11 for one dataset.
      required:
      - forearm_mass_kg
      - forearm_com_ratio
      - reference_load_n
      properties:
        forearm_com_ratio:
          type: number
          format: double
          description: 'Forearm centre of mass along the elbow–wrist line, a/b (Dempster: 0.43).'
        forearm_mass_kg:
          type: number
          format: double
          description: 'Forearm mass in kg (the paper: 2.5).'
        reference_load_n:
          type: number
          format: double
          description: |-
            The equivalent wrist load W at which the dataset's forces were computed (the paper: 150 N
            "including forearm mass").
    Method:
      type: string
      description: How an effort is evaluated.
      enum:
      - curve
      - surface
      - fe
    ModelOverrides:
      type: object
      description: |-
        Changes to the default model. Every field is optional; lengths by scale factor or absolute
        length (not both for one segment).
      properties:
        bone_young_mpa:
          type:
          - number
          - 'null'
          format: double
          description: Bone Young's modulus, MPa (default 17200, the paper's Table 1).
          maximum: 10000000
          exclusiveMinimum: 0
        cartilage_young_mpa:
          type:
          - number
          - 'null'
          format: double
          description: Cartilage Young's modulus, MPa (default 8).
          maximum: 100000
          exclusiveMinimum: 0
        forearm_length_mm:
          type:
          - number
          - 'null'
          format: double
          description: Elbow–wrist distance, mm. 0.5–2 times the default 253.8 mm; not together with `forearm_scale`.
          maximum: 507.5472785859461
          minimum: 126.88681964648653
        forearm_mass_kg:
          type:
          - number
          - 'null'
          format: double
          description: Forearm mass (ulna, radius and soft tissue), kg (default 2.5).
          maximum: 50
          exclusiveMinimum: 0
        forearm_scale:
          type:
          - number
          - 'null'
          format: double
          description: Forearm size relative to the default, 0.5–2.
          maximum: 2
          minimum: 0.5
        joint:
          oneOf:
          - $ref: '#/components/schemas/JointChoice'
            description: Joint model (default hinge).
          - type: 'null'
        rod_area_mm2:
          type:
          - number
          - 'null'
          format: double
          description: Muscle ROD cross-section, mm² (default 100).
          maximum: 10000
          exclusiveMinimum: 0
        rod_young_mpa:
          type:
          - number
          - 'null'
          format: double
          description: Muscle ROD Young's modulus, MPa (default 2000).
          maximum: 1000000
          exclusiveMinimum: 0
        upper_arm_length_mm:
          type:
          - number
          - 'null'
          format: double
          description: Shoulder–elbow distance, mm. 0.5–2 times the default 290.7 mm; not together with `upper_arm_scale`.
          maximum: 581.4487423668572
          minimum: 145.3621855917143
        upper_arm_mass_kg:
          type:
          - number
          - 'null'
          format: double
          description: Upper-arm mass, kg (default 4.3).
          maximum: 50
          exclusiveMinimum: 0
        upper_arm_scale:
          type:
          - number
          - 'null'
          format: double
          description: Upper-arm size relative to the default (geometric similarity about the elbow), 0.5–2.
          maximum: 2
          minimum: 0.5
      additionalProperties: false
      not:
        anyOf:
        - properties:
            upper_arm_length_mm:
              type: number
            upper_arm_scale:
              type: number
          required:
          - upper_arm_scale
          - upper_arm_length_mm
        - properties:
            forearm_length_mm:
              type: number
            forearm_scale:
              type: number
          required:
          - forearm_scale
          - forearm_length_mm
        description: A segment by scale factor or by length, not both (null counts as absent).
    Muscle:
      type: string
      description: One elbow muscle (a musculotendon unit modelled as one ROD element).
      enum:
      - long_biceps
      - short_biceps
      - brachialis
      - brachioradialis
      - long_triceps
      - lateral_triceps
      - medial_triceps
    MuscleCoefficients:
      type: object
      required:
      - curve
      - surface
      properties:
        curve:
          $ref: '#/components/schemas/CurveCoefficients'
        surface:
          $ref: '#/components/schemas/SurfaceCoefficients'
    MuscleGroup:
      type: string
      description: |-
        Which of the paper's two FE models a muscle belongs to: flexors carry a downward wrist load,
        extensors an upward one.
      enum:
      - flexors
      - extensors
    MuscleInfo:
      type: object
      required:
      - id
      - name
      - aliases
      - group
      - load_direction
      - fmax_n
      - datasets
      properties:
        aliases:
          type: array
          items:
            type: string
        datasets:
          type: array
          items:
            type: string
          description: Datasets that have data for this muscle.
        fmax_n:
          type: number
          format: double
          description: Maximum isometric force, N (Holzbaur et al. 2005).
        group:
          $ref: '#/components/schemas/MuscleGroup'
        id:
          $ref: '#/components/schemas/Muscle'
        load_direction:
          type: string
          description: 'Direction of the wrist load in this group''s model: `down` or `up`.'
        name:
          type: string
    MuscleList:
      type: object
      required:
      - muscles
      - groups
      properties:
        groups:
          type: array
          items:
            type: string
          description: Group names `muscle=` also accepts.
        muscles:
          type: array
          items:
            $ref: '#/components/schemas/MuscleInfo'
    MuscleName:
      type: string
      description: 'Muscle id, alias, or group: the seven ids, the three groups and the aliases.'
      enum:
      - long_biceps
      - short_biceps
      - brachialis
      - brachioradialis
      - long_triceps
      - lateral_triceps
      - medial_triceps
      - flexors
      - extensors
      - all
      - BIClong
      - biceps_long
      - BICshort
      - BRA
      - BRD
      - long_supinator
      - TRIlong
      - TRIlat
      - side_triceps
      - TRImed
      - medium_triceps
      - middle_triceps
    Problem:
      type: object
      description: An RFC 9457 problem details object, with the offending parameter and valid values when known.
      required:
      - type
      - title
      - status
      - detail
      properties:
        detail:
          type: string
          description: What exactly went wrong, for a human.
        parameter:
          type:
          - string
          - 'null'
          description: The query parameter, path segment or body field the problem is about.
        status:
          type: integer
          format: int32
          description: The HTTP status code (always an error status).
          maximum: 599
          minimum: 400
        title:
          type: string
          description: Short, human summary of the kind of problem.
        type:
          type: string
          description: A URI naming the kind of problem (stable; clients may switch on it).
          example: urn:elbow-effort:problem:out-of-range
        valid:
          type:
          - array
          - 'null'
          items:
            type: string
          description: The values that would have been accepted, when they are a short list.
    Sharing:
      type: string
      description: How a group's muscles share the moment.
      enum:
      - fe
      - rigid
      - static_optimization
    SingleMuscleName:
      type: string
      description: A muscle's id or alias (not a group).
      enum:
      - long_biceps
      - BIClong
      - biceps_long
      - short_biceps
      - BICshort
      - brachialis
      - BRA
      - brachioradialis
      - BRD
      - long_supinator
      - long_triceps
      - TRIlong
      - lateral_triceps
      - TRIlat
      - side_triceps
      - medial_triceps
      - TRImed
      - medium_triceps
      - middle_triceps
    SolveAnswer:
      oneOf:
      - $ref: '#/components/schemas/JobWithResult'
      - $ref: '#/components/schemas/ImmediateSolve'
      description: '`POST /solve`''s 200: a finished job with its result, or a solve answered at once.'
    SolveBody:
      type: object
      description: 'What to solve: one configuration at `angle`, or one per entry of `angles` (exactly one of the two).'
      properties:
        angle:
          type:
          - number
          - 'null'
          format: double
          description: One aperture, degrees (0–180). Give `angle` or `angles`, not both.
          example: 94.0
          maximum: 180
          minimum: 0
        angles:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
            maximum: 180
            minimum: 0
          description: |-
            Several apertures, degrees (at most 37; a sweep needs 3 distinct ones and defaults to
            the paper's 44…164 every 10).
          maxItems: 37
          minItems: 1
          uniqueItems: true
        direction:
          oneOf:
          - $ref: '#/components/schemas/Direction'
            description: '`down` (flexors), `up` (extensors) or `both` (default).'
          - type: 'null'
        fields:
          type:
          - boolean
          - 'null'
          description: |-
            Recover the stress fields (peak von Mises per body, and a solve's `.vtu`); default true.
            With `false` a solve is forces, balance and statics only — and a `/solve` of a model
            whose condensed segments are cached (hinge joint) answers at once, 200, without a job.
        geometry:
          oneOf:
          - $ref: '#/components/schemas/GeometryChoice'
            description: |-
              `linear` (default) or `nonlinear` (large rotation; docs/MODEL.md says how much it
              changes the forces).
          - type: 'null'
        h:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Mesh size, mm (default the model's 3.5; 1–20, and small enough sizes are refused when the
            solve would not fit in memory).
          example: 4.0
          maximum: 20
          minimum: 1
        load:
          type:
          - number
          - 'null'
          format: double
          description: External vertical wrist load, N (default 150).
          example: 150.0
          maximum: 10000
          minimum: 0
        model:
          oneOf:
          - $ref: '#/components/schemas/ModelOverrides'
            description: Changes to the default model.
          - type: 'null'
        solver:
          oneOf:
          - $ref: '#/components/schemas/SolverChoice'
            description: |-
              `auto` (default: direct where it fits in memory, else iterative), `direct` or
              `iterative`. Both give the same forces to 1e-6 where both fit.
          - type: 'null'
      additionalProperties: false
      examples:
      - angle: 94.0
        h: 8.0
      not:
        anyOf:
        - properties:
            angle:
              type: number
            angles:
              type: array
          required:
          - angle
          - angles
        - properties:
            angle:
              type: 'null'
            angles:
              type: 'null'
        description: Exactly one of `angle` and `angles` (null counts as absent).
    SolveResult:
      type: object
      description: |-
        What a `solve` job stores as its result: the sweep's rows and balance for the solved
        configuration(s), and the settings they came from.
      required:
      - rows
      - balance
      - settings
      - mesh
      - model_hash
      - timings
      properties:
        balance:
          type: array
          items:
            type: object
          description: |-
            Statics, joint reaction, wrist displacement and rotation, and peak von Mises per body and
            tissue of every solve.
        mesh:
          type: object
        model_hash:
          type: string
        rows:
          type: array
          items:
            type: object
          description: One row per angle, load case and muscle, at the requested load (with gravity).
        settings:
          type: object
        timings:
          type: object
        vtu:
          type:
          - object
          - 'null'
          description: |-
            Which configuration `result.vtu` holds; `null` when the solve recovered no fields (an
            immediate `"fields": false` answer, or a job without fields).
    SolverChoice:
      type: string
      description: The method of the sparse solves.
      enum:
      - auto
      - direct
      - iterative
    StressTissue:
      type: string
      description: 'Tissue of a `TissueStress`: bone or cartilage.'
      enum:
      - bone
      - cartilage
    SurfaceCoefficients:
      type: object
      description: Eq. 12 surface of one muscle, f(α, W), α in degrees and W the equivalent wrist load in N.
      required:
      - terms
      - coefficients
      - ci95
      - sse
      - r2
      - adj_r2
      - rmse
      - n
      - load_range_n
      properties:
        adj_r2:
          type: number
          format: double
        ci95:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
        coefficients:
          type: array
          items:
            type: number
            format: double
        load_range_n:
          type: array
          items:
            type: number
            format: double
          description: Range of W (N) the surface was fitted over.
          maxItems: 2
          minItems: 2
        n:
          type: integer
          minimum: 0
        r2:
          type: number
          format: double
        rmse:
          type: number
          format: double
        sse:
          type: number
          format: double
        terms:
          type: array
          items:
            type: string
          description: 'Term names in the order of `coefficients`: p00, p10, p01, p11, p20, p21, p30, p31, p40.'
    Sweep:
      type: object
      description: 'The sweep table: one row per angle, load case and muscle, and the statics of every solve.'
      required:
      - dataset
      - rows
      properties:
        balance:
          type:
          - array
          - 'null'
          items:
            $ref: '#/components/schemas/BalanceRow'
          description: Statics of every solve (absent for the paper's dataset, which does not publish it).
        dataset:
          type: string
        rows:
          type: array
          items:
            $ref: '#/components/schemas/SweepRow'
    SweepBody:
      type: object
      description: 'What to sweep: `angles` — at least 3 distinct, default the paper''s 44…164° every 10° — and no `angle`.'
      properties:
        angle:
          type: 'null'
          description: Not for a sweep (it takes `angles`); only null is accepted.
        angles:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
            maximum: 180
            minimum: 0
          description: |-
            Several apertures, degrees (at most 37; a sweep needs 3 distinct ones and defaults to
            the paper's 44…164 every 10).
          maxItems: 37
          minItems: 3
          uniqueItems: true
        direction:
          oneOf:
          - $ref: '#/components/schemas/Direction'
            description: '`down` (flexors), `up` (extensors) or `both` (default).'
          - type: 'null'
        fields:
          type:
          - boolean
          - 'null'
          description: |-
            Recover the stress fields (peak von Mises per body, and a solve's `.vtu`); default true.
            With `false` a solve is forces, balance and statics only — and a `/solve` of a model
            whose condensed segments are cached (hinge joint) answers at once, 200, without a job.
        geometry:
          oneOf:
          - $ref: '#/components/schemas/GeometryChoice'
            description: |-
              `linear` (default) or `nonlinear` (large rotation; docs/MODEL.md says how much it
              changes the forces).
          - type: 'null'
        h:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Mesh size, mm (default the model's 3.5; 1–20, and small enough sizes are refused when the
            solve would not fit in memory).
          example: 4.0
          maximum: 20
          minimum: 1
        load:
          type:
          - number
          - 'null'
          format: double
          description: External vertical wrist load, N (default 150).
          example: 150.0
          maximum: 10000
          minimum: 0
        model:
          oneOf:
          - $ref: '#/components/schemas/ModelOverrides'
            description: Changes to the default model.
          - type: 'null'
        solver:
          oneOf:
          - $ref: '#/components/schemas/SolverChoice'
            description: |-
              `auto` (default: direct where it fits in memory, else iterative), `direct` or
              `iterative`. Both give the same forces to 1e-6 where both fit.
          - type: 'null'
      additionalProperties: false
      examples:
      - angles:
        - 44.0
        - 104.0
        - 164.0
        h: 8.0
    SweepRow:
      type: object
      description: 'A row of the sweep table: one muscle at one angle in one load case.'
      required:
      - angle_deg
      - load_case
      - muscle
      - force_n
      - length_mm
      - gravity_n
      - per_newton
      properties:
        angle_deg:
          type: number
          format: double
        force_n:
          type: number
          format: double
        gravity_n:
          type: number
          format: double
          description: |-
            The part of `force_n` due to the forearm's weight, N (for the paper's table, Eq. 10's
            ±W_s'·F/150).
        length_mm:
          type: number
          format: double
        load_case:
          $ref: '#/components/schemas/MuscleGroup'
        moment_arm_mm:
          type:
          - number
          - 'null'
          format: double
        muscle:
          $ref: '#/components/schemas/Muscle'
        per_newton:
          type: number
          format: double
          description: Force per newton of external wrist load, N/N.
    TissueStress:
      type: object
      description: |-
        Peak von Mises stresses of one body's tissue in one FE solve. The nodal values behind them
        are averaged over this body's elements of this tissue only, never across bone and cartilage
        or across two bones at a node they share.
      required:
      - body
      - tissue
      - max_von_mises_mpa
      properties:
        body:
          type: string
          description: '`humerus`, `ulna` or `radius`.'
        max_von_mises_away_from_spiders_mpa:
          type:
          - number
          - 'null'
          format: double
          description: |-
            The same over the elements more than 2h (twice the mesh size) from every RBE2 spider
            node, where the rigid patches' stress concentrations have died down; null when no
            element of the tissue is that far.
        max_von_mises_mpa:
          type: number
          format: double
          description: Largest nodal von Mises stress, MPa.
        tissue:
          $ref: '#/components/schemas/StressTissue'
    Units:
      type: object
      description: Units of every number in an [`Effort`].
      required:
      - angle
      - force
      - load
      properties:
        angle:
          type: string
        force:
          type: string
        load:
          type: string
  securitySchemes:
    api_key:
      type: http
      scheme: bearer
      description: 'An API key from --api-keys-file or ELBOW_EFFORT_API_KEYS, as `Authorization: Bearer <key>` (or `X-Api-Key: <key>`)'
tags:
- name: effort
  description: Muscle efforts
- name: muscles
  description: The muscle catalogue
- name: datasets
  description: Sweeps and their fits
- name: plots
  description: The page's plots as SVG
- name: jobs
  description: Background FE re-solves
- name: operations
  description: Health and documents

