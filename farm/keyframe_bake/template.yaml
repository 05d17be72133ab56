specificationVersion: 'jobtemplate-2023-09'
# EXPR: a list job parameter, one task per scene file.
extensions:
  - EXPR
name: "AnimTools keyframe bake"
description: >-
  Runs one AnimTools keyframe bake (slerp, path, ik, dynamics or noise-transform) on each scene file, one task
  per scene, with the settings of a JSON file (the operator's property names, e.g. {"object": "Head",
  "target": "Goal", "frame_end": 48} for slerp), and saves each baked scene to OutputDir/<scene>.blend.
  Workers need Blender 4.2+ with the AnimTools extension enabled.
parameterDefinitions:
  - name: Command
    type: STRING
    default: slerp
    allowedValues: [slerp, path, ik, dynamics, noise-transform]
    description: The bake (`blender -c animtools <command> --help` lists its settings).
    userInterface:
      control: DROPDOWN_LIST
      label: Bake
      groupLabel: Bake
  - name: SceneFiles
    type: LIST[PATH]
    objectType: FILE
    dataFlow: IN
    minLength: 1
    description: The .blend files to bake.
    userInterface:
      control: CHOOSE_INPUT_FILE_LIST
      label: Scene files
      groupLabel: Bake
      fileFilters:
        - label: Blender files
          patterns: ["*.blend"]
  - name: Settings
    type: PATH
    objectType: FILE
    dataFlow: IN
    description: JSON object of the bake's settings, keyed by the operator's property names.
    userInterface:
      control: CHOOSE_INPUT_FILE
      label: Settings (JSON)
      groupLabel: Bake
      fileFilters:
        - label: JSON files
          patterns: ["*.json"]
  - name: OutputDir
    type: PATH
    objectType: DIRECTORY
    dataFlow: OUT
    description: Where the baked scenes (<scene>.blend) go.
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
  - name: Bake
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
            - "{{Param.Command}}"
            - "{{Task.Param.Scene}}"
            - "--spec"
            - "{{Param.Settings}}"
            - "--output"
            - "{{Param.OutputDir}}/{scene}.blend"
            - "--make-folders"
