serial: '037522251142'
color:
  width: 640
  height: 4294967296
  fx: 607.3
  fy: 607.1
  ppx: 321.2
  ppy: 243.9
depth:
  width: 640
  height: 480
  fx: 390.1
  fy: 390.1
  ppx: 320.0
  ppy: 240.0
