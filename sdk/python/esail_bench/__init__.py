"""esail-bench for Python: the bus payloads as ctypes structures (`esail_bench.bus_types`,
generated from the Rust types; see docs/contract.md) and the serve loop of a controller or
estimator of your own (`esail_bench.serve`, on iceoryx2's Python binding
`pip install iceoryx2==0.10.0`; see docs/your-controller.md)."""
