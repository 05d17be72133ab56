specificationVersion: 'jobtemplate-2023-09'
# EXPR: list job parameters (one task per scene file and object); TASK_CHUNKING: frame chunks.
extensions:
  - EXPR
  - TASK_CHUNKING
name: "AnimTools noise bake"
description: >-
  Bakes AnimTools noise displacement of meshes to PC2 point caches. Every scene file and object is baked in
  frame chunks, one task each, into part files; the Merge step then checks the parts and joins each object's
  into the one cache (byte for byte what a single bake of the frames writes), attaches the Mesh Cache modifier
  and saves the scene to OutputDir/<scene>.blend. Workers need Blender 4.2+ with the AnimTools extension
  enabled (`blender -c animtools --help` lists its commands).
parameterDefinitions:
  - name: SceneFiles
    type: LIST[PATH]
    objectType: FILE
    dataFlow: IN
    minLength: 1
    description: The .blend files to bake.
    userInterface:
      control: CHOOSE_INPUT_FILE_LIST
      label: Scene files
      groupLabel: Scenes
      fileFilters:
        - label: Blender files
          patterns: ["*.blend"]
  - name: Objects
    type: LIST[STRING]
    minLength: 1
    default: ["*"]
    description: >-
      The meshes to bake in every scene, one task each; "*" bakes every mesh of a scene in one task. A name
      holding a comma goes in double quotes, as in the operator's Objects field.
    userInterface:
      label: Objects
      groupLabel: Scenes
  - name: FrameStart
    type: INT
    default: 1
    description: First frame of the bake (also where the noise's time starts).
    userInterface:
      label: Start frame
      groupLabel: Frames
  - name: FrameEnd
    type: INT
    default: 250
    description: Last frame of the bake.
    userInterface:
      label: End frame
      groupLabel: Frames
  - name: ChunkSize
    type: INT
    default: 50
    minValue: 1
    maxValue: 150
    description: Frames per task. Each chunk writes a part file; the Merge step joins them.
    userInterface:
      label: Frames per task
      groupLabel: Frames
  - name: Settings
    type: PATH
    objectType: FILE
    dataFlow: IN
    default: ""
    description: >-
      Optional JSON object of noise settings keyed by the operator's property names, e.g.
      {"amplitude": 0.05, "octaves": 6, "seed": 3}. Empty: the operator's defaults.
    userInterface:
      control: CHOOSE_INPUT_FILE
      label: Settings (JSON)
      groupLabel: Noise
      fileFilters:
        - label: JSON files
          patterns: ["*.json"]
  - name: OutputDir
    type: PATH
    objectType: DIRECTORY
    dataFlow: OUT
    description: >-
      Where the caches (<scene>/<object>.pc2, their parts in <object>.pc2.parts/) and the baked scenes
      (<scene>.blend) go.
    userInterface:
      control: CHOOSE_DIRECTORY
      label: Output folder
      groupLabel: Output
  - name: Blender
    type: STRING
    default: blender
    minLength: 1
    description: The Blender executable on the workers (a path, or a name on their PATH).
    userInterface:
      label: Blender executable
      groupLabel: Workers
steps:
  - name: BakeParts
    parameterSpace:
      taskParameterDefinitions:
        - name: Scene
          type: PATH
          range: "{{RawParam.SceneFiles}}"
        - name: Object
          type: STRING
          range: "{{Param.Objects}}"
        - name: Frames
          type: CHUNK[INT]
          range: "{{Param.FrameStart}}-{{Param.FrameEnd}}"
          chunks:
            defaultTaskCount: "{{Param.ChunkSize}}"
            rangeConstraint: CONTIGUOUS
    script:
      actions:
        onRun:
          command: "{{Param.Blender}}"
          args:
            - "-c"
            - animtools
            - noise
            - "{{Task.Param.Scene}}"
            - "--objects"
            - "{{Task.Param.Object}}"
            - "--frames"
            - "{{Param.FrameStart}}-{{Param.FrameEnd}}"
            - "--chunk"
            - "{{Task.Param.Frames}}"
            - "--cache"
            - "{{Param.OutputDir}}/{scene}/{object}.pc2"
            - "{{ ['--spec', Param.Settings] if Param.Settings != '' else [] }}"
  - name: Merge
    dependencies:
      - dependsOn: BakeParts
    parameterSpace:
      taskParameterDefinitions:
        - name: Scene
          type: PATH
          range: "{{RawParam.SceneFiles}}"
    script:
      actions:
        onRun:
          command: "{{Param.Blender}}"
          args:
            - "-c"
            - animtools
            - merge
            - "{{Task.Param.Scene}}"
            - "--frames"
            - "{{Param.FrameStart}}-{{Param.FrameEnd}}"
            - "--cache"
            - "{{Param.OutputDir}}/{scene}/{object}.pc2"
            - "--output"
            - "{{Param.OutputDir}}/{scene}.blend"
            - "--make-folders"
            - "{{ ['--spec', Param.Settings] if Param.Settings != '' else [] }}"
            - "--objects"
            - "{{Param.Objects}}"
