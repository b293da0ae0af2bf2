# Arrow keys steer robot 0; the digits 0-9 pick local target points.
operator: keyboard
record_file: null
robot: 0
