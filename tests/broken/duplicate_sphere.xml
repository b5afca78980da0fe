<!-- expect: duplicate Sphere 1 -->
<Scene>
    <Cameras>
        <Camera id="1">
            <Position>0 0 10</Position>
            <Gaze>0 0 -1</Gaze>
            <Up>0 1 0</Up>
            <NearPlane>-1 1 -1 1</NearPlane>
            <NearDistance>1</NearDistance>
            <ImageResolution>40 30</ImageResolution>
            <ImageName>out.png</ImageName>
        </Camera>
    </Cameras>
    <Materials>
        <Material id="1">
            <DiffuseReflectance>0.5 0.5 0.5</DiffuseReflectance>
        </Material>
    </Materials>
    <VertexData>
        0 0 0
        1 0 0
        1 1 0
        0 1 0
    </VertexData>

    <Objects>
<Sphere id="1"><Material>1</Material><Center>1</Center><Radius>1</Radius></Sphere><Sphere id="1"><Material>1</Material><Center>2</Center><Radius>1</Radius></Sphere>
    </Objects>
</Scene>