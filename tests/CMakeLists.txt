# Cross-module tests (the CLI end to end). Module tests live in <module>/tests/.
