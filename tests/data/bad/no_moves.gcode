; only a comment
M104 S200
