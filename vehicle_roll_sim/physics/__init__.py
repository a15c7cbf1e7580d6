"""The vehicle physics: parameters, tyres, the 4-DOF and 14-DOF models, the compiled
integrator, the engine that runs them and the standard manoeuvres. Free of ROS and of file
formats: nodes, the CLI and the importers translate into these types and call them."""
