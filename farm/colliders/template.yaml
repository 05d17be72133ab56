specificationVersion: 'jobtemplate-2023-09'
# EXPR: list job parameters, one task per input file and object.
extensions:
  - EXPR
name: "AnimTools game colliders"
description: >-
  Makes game-engine collision volumes for meshes: one task per input file (.blend, .obj, .glb, .fbx, read with
  Blender's importers) and object. Each task writes OutputDir/<file>/<object>.<format> holding the mesh and its
  collider named as Unreal expects (UCX_<mesh>_00 for hulls and k-DOPs, UBX_ boxes, USP_ spheres). With
  Objects "*" one task writes a file for every mesh of its input. Workers need Blender 4.2+ with the AnimTools
  extension enabled.
parameterDefinitions:
  - name: InputFiles
    type: LIST[PATH]
    objectType: FILE
    dataFlow: IN
    minLength: 1
    description: The .blend, .obj, .glb or .fbx files.
    userInterface:
      control: CHOOSE_INPUT_FILE_LIST
      label: Input files
      groupLabel: Input
      fileFilters:
        - label: Scenes and meshes
          patterns: ["*.blend", "*.obj", "*.glb", "*.fbx"]
  - name: Objects
    type: LIST[STRING]
    minLength: 1
    default: ["*"]
    description: >-
      The meshes, one task each; "*" is every mesh of a file that is not a collider already (one task per file).
    userInterface:
      label: Objects
      groupLabel: Input
  - name: Kind
    type: STRING
    default: hull
    allowedValues: [hull, box, sphere, kdop]
    description: Convex hull, oriented box, bounding sphere or 18-plane k-DOP.
    userInterface:
      control: DROPDOWN_LIST
      label: Collider
      groupLabel: Colliders
  - name: Prefix
    type: STRING
    default: auto
    description: >-
      Name prefix; "auto" takes the kind's (UCX_, UBX_, USP_), anything else is used as it is.
    userInterface:
      label: Prefix
      groupLabel: Colliders
  - name: Format
    type: STRING
    default: fbx
    allowedValues: [fbx, glb, obj]
    description: The file format written.
    userInterface:
      control: DROPDOWN_LIST
      label: Format
      groupLabel: Output
  - name: OutputDir
    type: PATH
    objectType: DIRECTORY
    dataFlow: OUT
    description: Where OutputDir/<file>/<object>.<format> go.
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
  - name: Colliders
    parameterSpace:
      taskParameterDefinitions:
        - name: Input
          type: PATH
          range: "{{RawParam.InputFiles}}"
        - name: Object
          type: STRING
          range: "{{Param.Objects}}"
    script:
      actions:
        onRun:
          command: "{{Param.Blender}}"
          args:
            - "-c"
            - animtools
            - colliders
            - "{{Task.Param.Input}}"
            - "--objects"
            - "{{Task.Param.Object}}"
            - "--kind"
            - "{{Param.Kind}}"
            - "{{ ['--prefix', Param.Prefix] if Param.Prefix != 'auto' else [] }}"
            - "--output"
            - "{{Param.OutputDir}}/{scene}/{object}.{{Param.Format}}"
