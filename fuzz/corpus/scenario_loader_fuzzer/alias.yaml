&a {x: *a}
