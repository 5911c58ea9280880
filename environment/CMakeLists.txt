# environment/: see README in this folder (components owned per DESIGN.md).
