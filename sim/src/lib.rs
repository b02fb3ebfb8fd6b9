//! The LaC simulator: worlds, a ray-cast RGB-D camera, a Go1-sized robot and the
//! paper's scenarios, speaking the same protocol as a robot driver.
