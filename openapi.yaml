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
  /datasets:
    get:
      tags:
      - datasets
      summary: List datasets
      operationId: list_datasets
      responses:
        '200':
          description: Every loaded dataset
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DatasetList'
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
      responses:
        '200':
          description: The dataset
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DatasetDetail'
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
      responses:
        '200':
          description: Curves (Eq. 4) and surfaces (Eq. 12) with their statistics
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Coefficients'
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
      responses:
        '200':
          description: The sweep table
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Sweep'
            text/csv:
              schema:
                type: string
              example: |
                angle_deg,load_case,muscle,force_n,length_mm,moment_arm_mm
                44,flexors,long_biceps,244,373,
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
  /effort:
    get:
      tags:
      - effort
      summary: Muscle effort at an angle and load
      description: |-
        The force each selected muscle must develop to hold the load at the wrist at this aperture
        angle (isometric), from the dataset's fits, with the 95% band of the fit.
      operationId: get_effort
      parameters:
      - name: query
        in: query
        description: The query parameters (`muscle=…&angle=…&load=…`), as the properties of `EffortQueryParams`.
        required: true
        schema:
          $ref: '#/components/schemas/EffortQueryParams'
        style: form
        explode: true
      responses:
        '200':
          description: 'Effort of the muscle, or `{results: [...]}` for a group'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/EffortResponse'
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
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
  /metrics:
    get:
      tags:
      - operations
      summary: Prometheus metrics
      description: |-
        Request counts and latency histograms per route and status, effort evaluations, and (with the
        job queue) queue depth, jobs by state, job durations and FE stage timings.
      operationId: metrics
      responses:
        '200':
          description: Prometheus text exposition format 0.0.4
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
      responses:
        '200':
          description: The seven elbow muscles
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/MuscleList'
  /openapi.yaml:
    get:
      tags:
      - operations
      summary: This API's OpenAPI 3.1 document
      operationId: openapi_yaml
      responses:
        '200':
          description: The OpenAPI document (YAML)
          content:
            application/yaml:
              schema:
                type: string
  /readyz:
    get:
      tags:
      - operations
      summary: Readiness
      operationId: readyz
      responses:
        '200':
          description: Datasets are loaded; effort queries will be answered
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
        '503':
          description: Still loading or computing the start-up datasets
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
components:
  schemas:
    BalanceRow:
      type: object
      description: 'One solve''s statics: the external moment about the elbow axis and who carries it.'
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
        load_case:
          $ref: '#/components/schemas/MuscleGroup'
        muscle_moment_nmm:
          type: number
          format: double
    Coefficients:
      type: object
      description: Every muscle's fits, in DESIGN.md's shape.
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
    Effort:
      type: object
      description: The answer for one muscle, in DESIGN.md's shape.
      required:
      - dataset
      - muscle
      - group
      - angle_deg
      - load_n
      - wrist_equivalent_load_n
      - effort_n
      - ci95_n
      - fmax_n
      - utilization
      - method
      - extrapolated
      - slack
      - units
      properties:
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
        extrapolated:
          type: boolean
          description: |-
            True when the answer lies outside the data the fit was made on: an angle outside the
            dataset's range (`extrapolate=true`), or for a surface an equivalent load W outside its
            fitted range.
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
        muscle:
          $ref: '#/components/schemas/Muscle'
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
    EffortQueryParams:
      allOf:
      - type: object
        description: The parameters of `/effort`, one property each; an unknown parameter is a 400.
        required:
        - muscle
        - angle
        properties:
          angle:
            type: number
            format: double
            description: |-
              Aperture angle in degrees (180 = fully extended, 44 = strongly flexed). Without
              `extrapolate=true` it must lie in the dataset's angle range (44–164 for the built-in
              datasets).
            example: 119.0
            maximum: 180
            minimum: 0
          dataset:
            type: string
            description: 'Dataset id (see `/datasets`); default: the best one loaded (`fe`, else `paper`).'
            example: paper
            minLength: 1
          extrapolate:
            type: boolean
            description: Evaluate the fit outside the dataset's angle range.
            default: false
          include_forearm:
            type: boolean
            description: |-
              Add the forearm's own weight as W_s' = m·g·a/b at the wrist (Eq. 10–11). With `false`,
              `load` already is the equivalent wrist load W.
            default: true
          load:
            type: number
            format: double
            description: |-
              External vertical load at the wrist in N (down for flexors, up for extensors). Exactly one
              of `load` and `mass_kg` is required.
            example: 235.0
            maximum: 10000
            minimum: 0
          mass_kg:
            type: number
            format: double
            description: The load as a mass in kg held at the wrist (converted with g = 9.81 m/s²).
            maximum: 1000
            minimum: 0
          method:
            $ref: '#/components/schemas/Method'
            description: '`curve` (Eq. 4 scaled by W/150, Eq. 8) or `surface` (Eq. 12).'
            default: curve
          muscle:
            $ref: '#/components/schemas/MuscleName'
        additionalProperties: false
      - oneOf:
        - required:
          - load
        - required:
          - mass_kg
        description: Exactly one of `load` and `mass_kg`.
      - anyOf:
        - required:
          - extrapolate
          properties:
            extrapolate:
              type: boolean
              enum:
              - true
        - properties:
            angle:
              type: number
              maximum: 164
              minimum: 44
        description: 'Without `extrapolate=true`, `angle` lies in the dataset''s range: 44–164° for the built-in datasets (`paper`, and `fe` when loaded); another dataset''s range is its `angle_range_deg` in `/datasets/{id}`, outside which the answer is 422.'
      description: 'The query string of `/effort`: one parameter per property.'
    EffortResponse:
      oneOf:
      - $ref: '#/components/schemas/Effort'
      - $ref: '#/components/schemas/EffortGroup'
      description: One muscle's effort, or a group's.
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
        status:
          type: string
          description: '`ok` when the process serves requests; `ready` when it can answer effort queries.'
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
      - brachii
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
      description: The sweep table in DESIGN.md's shape.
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
    SweepRow:
      type: object
      description: A row of the sweep table, in DESIGN.md's shape.
      required:
      - angle_deg
      - load_case
      - muscle
      - force_n
      - length_mm
      properties:
        angle_deg:
          type: number
          format: double
        force_n:
          type: number
          format: double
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
tags:
- name: effort
  description: Muscle efforts
- name: muscles
  description: The muscle catalogue
- name: datasets
  description: Sweeps and their fits
- name: operations
  description: Health and documents

