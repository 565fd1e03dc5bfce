# JSON <-> core structs (added with the report).
