operator: none
