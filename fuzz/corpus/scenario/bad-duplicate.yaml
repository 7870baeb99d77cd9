controller:
  k_p: 1
  k_p: 2
