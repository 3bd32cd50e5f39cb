%YA%YAML !!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!:
? camera_model:lution: [640, 480WWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWWW]
m5»
  0 -S¬t9except 0, 1]
