units: m
body: ÿþ
