# No local target points: the policy always sees the global goal.
enabled: false
