<!-- expect: transformation is not finite and invertible -->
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
<Transformations><Scaling id="1">1e-30 1e-30 1e-30</Scaling></Transformations>
    <Objects>
<Mesh id="1"><Material>1</Material><Transformations>s1</Transformations><Faces>1 2 3 1 3 4</Faces></Mesh>
    </Objects>
</Scene>