"""esail-bench for Python: the bus payloads as ctypes structures (`esail_bench.bus_types`,
generated from the Rust types; see docs/contract.md)."""
